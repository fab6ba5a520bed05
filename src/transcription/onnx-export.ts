/**
 * Writes an Mlp as an ONNX model with onnx-proto (no Python): input "features" [N, nIn] float32,
 * per layer MatMul + Add (+ Relu between layers), then Softmax(axis = -1) -> "probs" [N, nClasses].
 * Opset 17 and ir_version 8, well inside what onnxruntime-web 1.31 accepts (../shared/toolchain.md 3).
 * Node-only (training time): onnx-proto is a dev dependency; inference needs only the bytes.
 */
import onnxProto from 'onnx-proto';
import { FormatError } from '../core/errors.ts';
import type { Mlp } from './mlp.ts';
import { ONNX_INPUT, ONNX_OUTPUT } from './onnx-names.ts';

export { ONNX_INPUT, ONNX_OUTPUT };

const { onnx } = onnxProto;

function floatTensor(
  name: string,
  dims: number[],
  values: Float32Array,
): InstanceType<typeof onnx.TensorProto> {
  // raw_data is little-endian float32; copy so the buffer is exactly the tensor's bytes.
  const bytes = new Uint8Array(values.length * 4);
  const view = new DataView(bytes.buffer);
  for (let i = 0; i < values.length; i++) view.setFloat32(i * 4, values[i], true);
  return onnx.TensorProto.create({ name, dims, dataType: onnx.TensorProto.DataType.FLOAT, rawData: bytes });
}

function valueInfo(name: string, dims: (number | string)[]): InstanceType<typeof onnx.ValueInfoProto> {
  return onnx.ValueInfoProto.create({
    name,
    type: onnx.TypeProto.create({
      tensorType: onnx.TypeProto.Tensor.create({
        elemType: onnx.TensorProto.DataType.FLOAT,
        shape: onnx.TensorShapeProto.create({
          dim: dims.map((d) =>
            typeof d === 'number'
              ? onnx.TensorShapeProto.Dimension.create({ dimValue: d })
              : onnx.TensorShapeProto.Dimension.create({ dimParam: d }),
          ),
        }),
      }),
    }),
  });
}

export function mlpToOnnx(mlp: Mlp, docString = 'laughmotion pseudo-phoneme frame classifier'): Uint8Array {
  const nodes: InstanceType<typeof onnx.NodeProto>[] = [];
  const inits: InstanceType<typeof onnx.TensorProto>[] = [];
  let cur = ONNX_INPUT;
  const L = mlp.layers.length;
  mlp.layers.forEach((layer, l) => {
    const w = `W${l}`;
    const b = `b${l}`;
    inits.push(floatTensor(w, [layer.nIn, layer.nOut], layer.w));
    inits.push(floatTensor(b, [layer.nOut], layer.b));
    nodes.push(
      onnx.NodeProto.create({ name: `matmul${l}`, opType: 'MatMul', input: [cur, w], output: [`mm${l}`] }),
    );
    nodes.push(
      onnx.NodeProto.create({ name: `add${l}`, opType: 'Add', input: [`mm${l}`, b], output: [`z${l}`] }),
    );
    cur = `z${l}`;
    if (l + 1 < L) {
      nodes.push(
        onnx.NodeProto.create({ name: `relu${l}`, opType: 'Relu', input: [cur], output: [`h${l}`] }),
      );
      cur = `h${l}`;
    }
  });
  nodes.push(
    onnx.NodeProto.create({
      name: 'softmax',
      opType: 'Softmax',
      input: [cur],
      output: [ONNX_OUTPUT],
      attribute: [
        onnx.AttributeProto.create({ name: 'axis', type: onnx.AttributeProto.AttributeType.INT, i: -1 }),
      ],
    }),
  );
  const graph = onnx.GraphProto.create({
    name: 'phone_mlp',
    node: nodes,
    initializer: inits,
    input: [valueInfo(ONNX_INPUT, ['N', mlp.layers[0].nIn])],
    output: [valueInfo(ONNX_OUTPUT, ['N', mlp.layers[L - 1].nOut])],
  });
  const model = onnx.ModelProto.create({
    irVersion: 8,
    producerName: 'laughmotion',
    producerVersion: '0.1.0',
    docString,
    opsetImport: [onnx.OperatorSetIdProto.create({ domain: '', version: 17 })],
    graph,
  });
  return onnx.ModelProto.encode(model).finish();
}

/** The Mlp back from an ONNX model written by mlpToOnnx (its W<l>, b<l> initializers), to fine-tune it. */
export function mlpFromOnnx(bytes: Uint8Array, file = 'phones.onnx'): Mlp {
  let model: InstanceType<typeof onnx.ModelProto>;
  try {
    model = onnx.ModelProto.decode(bytes);
  } catch (e) {
    throw new FormatError(file, 'model bytes', 'an ONNX model', (e as Error).message);
  }
  const inits = new Map((model.graph?.initializer ?? []).map((t) => [t.name ?? '', t]));
  const floats = (name: string): { dims: number[]; v: Float32Array } => {
    const t = inits.get(name);
    if (!t?.rawData)
      throw new FormatError(file, `initializer ${name}`, 'a float tensor written by mlpToOnnx');
    const raw = t.rawData;
    const view = new DataView(raw.buffer, raw.byteOffset, raw.byteLength);
    const v = new Float32Array(raw.byteLength / 4);
    for (let i = 0; i < v.length; i++) v[i] = view.getFloat32(i * 4, true);
    return { dims: (t.dims ?? []).map(Number), v };
  };
  const layers: Mlp['layers'] = [];
  for (let l = 0; inits.has(`W${l}`); l++) {
    const w = floats(`W${l}`);
    const b = floats(`b${l}`);
    const [nIn, nOut] = w.dims;
    if (b.v.length !== nOut || w.v.length !== nIn * nOut)
      throw new FormatError(file, `initializer W${l}`, `a ${nIn} x ${nOut} matrix with ${nOut} biases`);
    layers.push({ nIn, nOut, w: w.v, b: b.v });
  }
  if (layers.length === 0) throw new FormatError(file, 'initializers', 'the W0, b0, ... of a frame MLP');
  return { layers };
}
