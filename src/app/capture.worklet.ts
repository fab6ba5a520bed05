/// <reference path="./audio-worklet.d.ts" />
/** Posts the mono mix of its input to the main thread in blocks of about 20 ms. */
class CaptureProcessor extends AudioWorkletProcessor {
  private buf = new Float32Array(1024);
  private n = 0;

  process(inputs: Float32Array[][]): boolean {
    const chans = inputs[0];
    if (!chans || chans.length === 0) return true;
    const len = chans[0].length;
    for (let i = 0; i < len; i++) {
      let s = 0;
      for (const c of chans) s += c[i];
      this.buf[this.n++] = s / chans.length;
      if (this.n === this.buf.length) {
        this.port.postMessage(this.buf, [this.buf.buffer]);
        this.buf = new Float32Array(1024);
        this.n = 0;
      }
    }
    return true;
  }
}
registerProcessor('laughmotion-capture', CaptureProcessor);
