// Checks server/openapi.json three ways:
//  1. it is a valid OpenAPI 3.0 document (@apidevtools/swagger-parser, the JSON Schema of the spec);
//  2. a typed client generates from it (openapi-typescript) and web_calls.ts, the page's API
//     calls written against that client, type-checks (tsc --noEmit): paths, methods, query
//     parameters, request bodies and the response fields the page reads;
//  3. every API call in web/src is one web_calls.ts covers, and exists in the spec.
// Usage: node check.mjs [--spec FILE] [--web-src DIR]. Exit 0 when all pass.
import SwaggerParser from '@apidevtools/swagger-parser';
import openapiTS, { astToString } from 'openapi-typescript';
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, readdirSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const arg = (name, fallback) => {
  const i = process.argv.indexOf(name);
  return i > 0 ? resolve(process.argv[i + 1]) : fallback;
};
const specPath = arg('--spec', resolve(here, '../../server/openapi.json'));
const webSrc = arg('--web-src', resolve(here, '../../web/src'));
const failures = [];
const fail = (msg) => failures.push(msg);

// 1. Validity.
const specText = readFileSync(specPath, 'utf8');
const spec = JSON.parse(specText);
try {
  await SwaggerParser.validate(structuredClone(spec));
  console.log(`ok: ${specPath} is a valid OpenAPI ${spec.openapi} document`);
} catch (e) {
  fail(`${specPath} is not a valid OpenAPI document:\n${e.message}`);
}

// 2. Typed client and the type check.
const ast = await openapiTS(new URL(`file://${specPath}`));
mkdirSync(join(here, 'generated'), { recursive: true });
writeFileSync(join(here, 'generated', 'api.d.ts'), astToString(ast));
console.log('ok: generated/api.d.ts from the spec (openapi-typescript)');
try {
  execFileSync(process.execPath, [join(here, 'node_modules', 'typescript', 'bin', 'tsc'), '--noEmit', '-p', join(here, 'tsconfig.json')],
    { stdio: 'pipe', encoding: 'utf8' });
  console.log('ok: web_calls.ts type-checks against the generated client (tsc --noEmit)');
} catch (e) {
  fail(`web_calls.ts does not type-check against the spec:\n${e.stdout}${e.stderr}`);
}

// 3. The page's calls: api.get/post/del/binary/url with a literal path (template parts become
// "{}"), or a path parameter of a helper method whose callers pass literals.
const norm = (p) => `/api/${p.replace(/^\/*(api\/)?/, '').replace(/\$\{[^}]*\}/g, '{}')}`;
const verb = { get: 'get', binary: 'get', url: 'get', post: 'post', del: 'delete' };
const pageCalls = new Map();  // "get /api/srm/{}" -> "file:line"
for (const file of readdirSync(webSrc).filter((f) => f.endsWith('.js'))) {
  if (file === 'api.js') continue;  // the client itself (waitForJob is below)
  const text = readFileSync(join(webSrc, file), 'utf8');
  const lineOf = (i) => `${file}:${text.slice(0, i).split('\n').length}`;
  for (const m of text.matchAll(/\bapi\.(get|post|del|binary|url)\(\s*(?:(['`])((?:(?!\2).)*)\2|([A-Za-z_$][\w$]*))/g)) {
    const method = verb[m[1]];
    if (m[3] !== undefined) {
      pageCalls.set(`${method} ${norm(m[3])}`, lineOf(m.index));
      continue;
    }
    // A variable: the enclosing method's parameter, so take the literals its callers pass.
    const before = text.slice(0, m.index);
    const fns = [...before.matchAll(/^\s*(?:async\s+)?([A-Za-z_$][\w$]*)\(([^)]*)\)\s*\{/gm)];
    const fn = fns.at(-1);
    if (!fn || !fn[2].split(',').map((s) => s.trim()).includes(m[4])) {
      fail(`${lineOf(m.index)}: api.${m[1]}(${m[4]}, ...) has a path this check cannot resolve`);
      continue;
    }
    const callers = [...text.matchAll(new RegExp(`\\.${fn[1]}\\(\\s*(['\`])((?:(?!\\1).)*)\\1`, 'g'))];
    if (callers.length === 0) fail(`${lineOf(m.index)}: no literal callers of ${fn[1]}()`);
    for (const c of callers) pageCalls.set(`${method} ${norm(c[2])}`, lineOf(c.index));
  }
}
pageCalls.set('get /api/jobs/{}', 'api.js (waitForJob)');
const specCalls = new Set();
for (const [p, item] of Object.entries(spec.paths))
  for (const m of ['get', 'post', 'delete', 'put', 'patch']) if (item[m]) specCalls.add(`${m} ${p.replace(/\{[^}]*\}/g, '{}')}`);
const calls = readFileSync(join(here, 'web_calls.ts'), 'utf8');
const covered = new Set([...calls.matchAll(/\b(get|post|del)\(\s*'([^']*)'/g)].map((m) => `${verb[m[1]]} ${m[2].replace(/\{[^}]*\}/g, '{}')}`));
for (const [call, where] of pageCalls) {
  if (!specCalls.has(call)) fail(`${where}: ${call} is not in the spec`);
  else if (!covered.has(call)) fail(`${where}: ${call} is not covered by web_calls.ts (add it there, typed)`);
}
console.log(`ok: ${pageCalls.size} distinct API calls found in the page`);

if (failures.length) {
  console.error(`\nFAILED (${failures.length}):\n${failures.join('\n\n')}`);
  process.exit(1);
}
console.log('openapi checks: 3 passed, 0 failed');
