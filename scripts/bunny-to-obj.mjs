// Converts the npm package `bunny` (the Stanford bunny as JavaScript arrays) into
// assets/bunny.obj. Run once; the output is committed.
//
//   cd /tmp && npm pack bunny@1.0.1 && tar xzf bunny-1.0.1.tgz
//   node scripts/bunny-to-obj.mjs /tmp/package/index.js > assets/bunny.obj
//
// Only positions and triangles are written: the renderer computes vertex normals for
// meshes that carry none, and this mesh is its test of that path.
import { createRequire } from "node:module";
import path from "node:path";

const source = process.argv[2];
if (!source) {
  console.error("usage: node scripts/bunny-to-obj.mjs PATH/TO/bunny/index.js");
  process.exit(2);
}
const bunny = createRequire(import.meta.url)(path.resolve(source));

const lines = [
  "# The Stanford bunny, Stanford 3D Scanning Repository",
  "# (http://graphics.stanford.edu/data/3Dscanrep/), as packaged by the npm package",
  "# `bunny` 1.0.1 (Mikola Lysenko, public domain). Converted by scripts/bunny-to-obj.mjs.",
  `# ${bunny.positions.length} vertices, ${bunny.cells.length} triangles; +Y up.`,
  "o bunny",
];
for (const [x, y, z] of bunny.positions) lines.push(`v ${x} ${y} ${z}`);
for (const [a, b, c] of bunny.cells) lines.push(`f ${a + 1} ${b + 1} ${c + 1}`);
process.stdout.write(lines.join("\n") + "\n");
