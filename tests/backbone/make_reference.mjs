// Regenerates tests/backbone/centernet_reference.{bin,json}: inner activations of the CenterNet
// graph model run by TF.js itself (the pure-JavaScript CPU backend), the reference that
// test_mobilenet_import compares the C++ import against.
//
//   mkdir -p /tmp/tfjs-ref && cd /tmp/tfjs-ref && npm install @tensorflow/tfjs@4.22.0
//   NODE_PATH=/tmp/tfjs-ref/node_modules node tests/backbone/make_reference.mjs
//
// (run from the repository root; ignore npm's banner about tfjs-node.)
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';

const require = createRequire(path.join(process.env.NODE_PATH || '/tmp/tfjs-ref/node_modules', 'x.js'));
const tf = require('@tensorflow/tfjs');

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '..', '..');
const modelDir = path.join(root, 'models', 'centernet');

// The fixed input: 1 x H x W x 3, integer RGB values 0-255 from a smooth pattern.
const H = 128, W = 192;
function pixel(y, x, c) {
  const v = 127.5 + 127.5 * Math.sin(0.11 * x + 0.07 * y + 2.1 * c) * Math.cos(0.05 * x - 0.09 * y + c);
  return Math.min(255, Math.max(0, Math.round(v)));
}

const graph = JSON.parse(fs.readFileSync(path.join(modelDir, 'centernet.json'), 'utf8'));
const bin = fs.readFileSync(path.join(modelDir, 'centernet.bin'));
const weightData = bin.buffer.slice(bin.byteOffset, bin.byteOffset + bin.byteLength);
const specs = graph.weightsManifest.flatMap((g) => g.weights);

// The head's ResizeBilinear sizes are constants folded for the 512 x 512 signature; set them
// to twice their input size at this resolution (the C++ import upsamples x2 at any size).
const resize = {
  'tower_0/CenternetHead/c5_upsample/up_sampling2d/mul': [H / 16, W / 16],
  'tower_0/CenternetHead/c4_upsample/up_sampling2d_1/mul': [H / 8, W / 8],
  'tower_0/CenternetHead/c3_upsample/up_sampling2d_2/mul': [H / 4, W / 4],
};
{
  let offset = 0;
  const view = new DataView(weightData);
  for (const s of specs) {
    const n = s.shape.reduce((a, b) => a * b, 1);
    if (resize[s.name]) resize[s.name].forEach((v, i) => view.setInt32(offset + 4 * i, v, true));
    offset += n * (s.dtype === 'int32' ? 4 : s.quantization ? 2 : 4);
  }
}

// The placeholder is declared 1 x 512 x 512 x 3; declare H and W free so TF.js takes H x W.
for (const node of graph.modelTopology.node)
  if (node.name === 'tower_0/images') node.attr.shape.shape.dim = [{ size: '1' }, { size: '-1' }, { size: '-1' }, { size: '3' }];

const outputs = [
  { name: 'stride4', node: 'tower_0/CenternetHead/mul' },
  { name: 'stride8', node: 'tower_0/MobilenetV3/expanded_conv_5/add' },
  { name: 'stride16', node: 'tower_0/MobilenetV3/expanded_conv_11/add' },
  { name: 'stride32', node: 'tower_0/extern1/hard_swish/mul_1' },
];

await tf.setBackend('cpu');
const model = await tf.loadGraphModel(tf.io.fromMemory({
  modelTopology: graph.modelTopology, weightSpecs: specs, weightData,
  format: graph.format, generatedBy: graph.generatedBy, convertedBy: graph.convertedBy,
}));

const image = new Uint8Array(H * W * 3);
for (let y = 0; y < H; ++y)
  for (let x = 0; x < W; ++x)
    for (let c = 0; c < 3; ++c) image[(y * W + x) * 3 + c] = pixel(y, x, c);
const input = tf.tensor4d(Float32Array.from(image), [1, H, W, 3]);
const t0 = Date.now();
const results = model.execute(input, outputs.map((o) => o.node));
console.log(`forward ${Date.now() - t0} ms`);

// Layout: the input image (uint8, H x W x 3), then each output as float32 NHWC, little-endian.
const chunks = [Buffer.from(image.buffer)];
const entries = [{ name: 'input', node: 'tower_0/images', dtype: 'uint8', shape: [1, H, W, 3], offset: 0 }];
let offset = image.byteLength;
outputs.forEach((o, i) => {
  const data = results[i].dataSync();
  const buf = Buffer.from(new Float32Array(data).buffer);
  let maxAbs = 0;
  for (const v of data) maxAbs = Math.max(maxAbs, Math.abs(v));
  entries.push({ ...o, dtype: 'float32', shape: results[i].shape, offset, max_abs: maxAbs });
  console.log(o.name, o.node, results[i].shape, 'max |x|', maxAbs);
  chunks.push(buf);
  offset += buf.byteLength;
});
fs.writeFileSync(path.join(here, 'centernet_reference.bin'), Buffer.concat(chunks));
fs.writeFileSync(path.join(here, 'centernet_reference.json'), JSON.stringify({
  generator: 'tests/backbone/make_reference.mjs', tfjs: tf.version.tfjs, backend: tf.getBackend(),
  layout: 'NHWC, little-endian, offsets in bytes into centernet_reference.bin',
  note: 'input: round(127.5 + 127.5 sin(0.11x + 0.07y + 2.1c) cos(0.05x - 0.09y + c)) clamped to 0..255; head resize sizes set to 2x their input',
  tensors: entries,
}, null, 1) + '\n');
