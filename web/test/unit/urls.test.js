import { test } from 'node:test';
import assert from 'node:assert/strict';
import { apiPath, apiUrl, relativeLink, tokenFromLocation } from '../../src/urls.js';

test('api paths are relative whatever the input', () => {
  assert.equal(apiPath('srm/x'), 'api/srm/x');
  assert.equal(apiPath('/api/srm/x'), 'api/srm/x');
  assert.equal(apiPath('api/srm/x'), 'api/srm/x');
  assert.ok(!apiUrl('/api/health').startsWith('/'));
});

test('query strings skip empty values and encode the rest', () => {
  assert.equal(apiUrl('srm/a/slice', { axis: 'y', min: -0.22, max: -0.21 }), 'api/srm/a/slice?axis=y&min=-0.22&max=-0.21');
  assert.equal(apiUrl('robot/meshes', { set: 'visual', x: undefined, y: null, z: '' }), 'api/robot/meshes?set=visual');
  assert.equal(apiUrl('a', { q: 'a b&c' }), 'api/a?q=a+b%26c');
});

test('a token goes into the query as access_token', () => {
  assert.equal(apiUrl('srm/a/points.ply', { color: 'manipulability' }, 's3cr et'),
    'api/srm/a/points.ply?color=manipulability&access_token=s3cr+et');
});

test('server links are made relative', () => {
  assert.equal(relativeLink('/api/srm/x/points'), 'api/srm/x/points');
  assert.equal(relativeLink(''), '');
  assert.equal(relativeLink(undefined), '');
});

test('tokens come from the hash or the query', () => {
  assert.equal(tokenFromLocation({ hash: '#token=abc', search: '' }), 'abc');
  assert.equal(tokenFromLocation({ hash: '', search: '?token=q' }), 'q');
  assert.equal(tokenFromLocation({ hash: '', search: '' }), '');
});
