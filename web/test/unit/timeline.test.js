import { test } from 'node:test';
import assert from 'node:assert/strict';
import { formatTime, Timeline } from '../../src/timeline.js';

const times = [0, 0.01, 0.02, 0.03, 0.04, 0.05];

test('frames are found by time', () => {
  const tl = new Timeline(times);
  assert.equal(tl.frameAt(-1), 0);
  assert.equal(tl.frameAt(0.015), 1);
  assert.equal(tl.frameAt(0.02), 2);
  assert.equal(tl.frameAt(99), 5);
  assert.ok(Math.abs(tl.duration - 0.05) < 1e-12);
});

test('play advances by wall time times speed and stops at the end', () => {
  const tl = new Timeline(times);
  tl.play();
  assert.equal(tl.tick(0.025), true);
  assert.equal(tl.frame, 2);
  tl.setSpeed(0.5);
  tl.tick(0.02);
  assert.equal(tl.frame, 3);
  tl.tick(10);
  assert.equal(tl.frame, 5);
  assert.equal(tl.playing, false);
  tl.play();  // from the end: starts again
  assert.equal(tl.frame, 0);
  assert.throws(() => tl.setSpeed(0), /positive/);
});

test('pause stops time; step moves whole frames and pauses', () => {
  const tl = new Timeline(times);
  tl.play();
  tl.pause();
  assert.equal(tl.tick(1), false);
  assert.equal(tl.step(2), 2);
  assert.equal(tl.step(-5), 0);
  tl.play();
  tl.step(1);
  assert.equal(tl.playing, false);
  assert.equal(tl.step(100), 5);
});

test('scrubbing clamps to the trajectory', () => {
  const tl = new Timeline(times);
  assert.equal(tl.seekFraction(0.5), 2);
  assert.ok(Math.abs(tl.fraction - 0.5) < 1e-9);
  assert.equal(tl.seek(-3), 0);
  assert.equal(tl.seek('x'), 0);
  assert.equal(tl.seekFraction(2), 5);
});

test('looping wraps around', () => {
  const tl = new Timeline(times);
  tl.loop = true;
  tl.play();
  tl.tick(0.065);
  assert.equal(tl.playing, true);
  assert.equal(tl.frame, 1);
});

test('bad timelines are refused', () => {
  assert.throws(() => new Timeline([]), /at least one/);
  assert.throws(() => new Timeline([0, 1, 0.5]), /must not decrease/);
  assert.equal(formatTime(0.5, 2), '0.50 / 2.00 s');
});
