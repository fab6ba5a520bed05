/**
 * Writes an Mlp as an ONNX model with onnx-proto (no Python): input "features" [N, nIn] float32,
 * per layer MatMul + Add (+ Relu between layers), then Softmax(axis = -1) -> "probs" [N, nClasses].
 * Opset 17 and ir_version 8, well inside what onnxruntime-web 1.31 accepts (../shared/toolchain.md 3).
 * Node-only (training time): onnx-proto is a dev dependency; inference needs only the bytes.
 */
import onnxProto from 'onnx-proto';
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
