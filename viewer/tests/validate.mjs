// Validates a .glb with the Khronos glTF validator: prints its issues and exits 1 when it
// reports any error (warnings and infos are printed, not fatal). Usage: node validate.mjs FILE.glb
import { readFile } from 'node:fs/promises';
import validator from 'gltf-validator';

const path = process.argv[2];
if (!path) {
  console.error('usage: node validate.mjs FILE.glb');
  process.exit(2);
}
const bytes = new Uint8Array(await readFile(path));
const report = await validator.validateBytes(bytes, { uri: path, maxIssues: 50 });
const { numErrors, numWarnings, numInfos, messages } = report.issues;
for (const m of messages) console.log(`${['error', 'warning', 'info', 'hint'][m.severity]} ${m.code} ${m.pointer ?? ''}: ${m.message}`);
console.log(`${path}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos; ` +
            `${report.info?.totalVertexCount ?? '?'} vertices, ${report.info?.totalTriangleCount ?? '?'} triangles`);
process.exit(numErrors > 0 ? 1 : 0);
