// Copies the third-party browser files the dashboard loads from node_modules
// into frontend/vendor/, which `wsmoe serve` serves at /vendor/ and the C++
// build embeds. Run after `npm ci`:  npm run vendor
import { mkdirSync, readFileSync, writeFileSync, existsSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const out = join(root, 'vendor');

/** [source under node_modules, target under vendor/, transform] */
const files = [
  ['chart.js/dist/chart.umd.min.js', 'chart.umd.js',
    // No source map is shipped, so drop the comment that points at one.
    (text) => text.replace(/\n?\/\/# sourceMappingURL=\S+\s*$/, '\n')],
  ['chart.js/LICENSE.md', 'chart.js.LICENSE.md', (text) => text],
];

mkdirSync(out, { recursive: true });
for (const [source, target, transform] of files) {
  const path = join(root, 'node_modules', source);
  if (!existsSync(path)) {
    console.error(`vendor: ${path} is missing; run \`npm ci\` in frontend/ first`);
    process.exit(1);
  }
  writeFileSync(join(out, target), transform(readFileSync(path, 'utf8')));
  console.log(`vendor: ${source} -> vendor/${target}`);
}
const version = JSON.parse(readFileSync(join(root, 'node_modules/chart.js/package.json'), 'utf8')).version;
writeFileSync(join(out, 'VERSIONS.txt'), `chart.js ${version}\n`);
