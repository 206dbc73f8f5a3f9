// Bundles the page into OUTDIR (the build tree: web/viewer/CMakeLists.txt): viewer.js (src/main.js
// with three.js, one ES module, no CDN), index.html and style.css. Usage: node build.mjs OUTDIR
import { build } from 'esbuild';
import { copyFileSync, mkdirSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const out = process.argv[2];
if (!out) {
  console.error('usage: node build.mjs OUTDIR');
  process.exit(2);
}
mkdirSync(out, { recursive: true });
await build({
  entryPoints: [join(here, 'src/main.js')],
  bundle: true,
  format: 'esm',
  minify: true,
  target: 'es2020',
  outfile: join(out, 'viewer.js'),
  logLevel: 'warning',
  legalComments: 'eof',
});
for (const f of ['index.html', 'style.css']) copyFileSync(join(here, f), join(out, f));
