/** Tensor names of the exported classifier, shared by the exporter (Node) and the runner (anywhere). */
export const ONNX_INPUT = 'features';
export const ONNX_OUTPUT = 'probs';
