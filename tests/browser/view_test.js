// `boogie view` in a real browser, as a person would use it: Debian's headless Chromium
// (/usr/bin/chromium) driven by playwright-core from web/viewer/node_modules.
//
// Walks the robot for 2 s (seeded), serves the run with `boogie view --port 0`, loads the page,
// and checks the screenshot (not blank; the background at a corner, the trunk at its centre's
// projection, green feet where the feet in contact project; the commanded path; a walk on steps'
// terrain drawn with its blocks), that scrubbing the time slider
// changes the pose and the picture, that play advances the time, and that SIGTERM stops the
// server with exit 0. Screenshots stay in WORK_DIR. Any failure: exit 1 and one line naming it.
//
// Usage: node view_test.js BOOGIE_EXE VIEWER_SOURCE_DIR WORK_DIR
'use strict';
const { spawn, spawnSync } = require('node:child_process');
const fs = require('node:fs');
const path = require('node:path');

const [boogie, viewerDir, workDir] = process.argv.slice(2).map((a) => path.resolve(a));
if (process.argv.length !== 5) {
  console.error('usage: node view_test.js BOOGIE_EXE VIEWER_SOURCE_DIR WORK_DIR');
  process.exit(2);
}
const kChromium = '/usr/bin/chromium';
for (const [need, what] of [[kChromium, "Debian's chromium"], [path.join(viewerDir, 'node_modules', 'playwright-core'), 'playwright-core']]) {
  if (!fs.existsSync(need)) {
    console.error(`view_test: FAIL: no ${need} (${what}): run bash tools/scripts/install-deps.sh`);
    process.exit(1);
  }
}
const { chromium } = require(path.join(viewerDir, 'node_modules', 'playwright-core'));
const { PNG } = require(path.join(viewerDir, 'node_modules', 'pngjs'));

/// {width, height, rgb(x, y) → [r, g, b]} of a screenshot (pngjs decodes it to RGBA).
function decodePng(buffer) {
  const png = PNG.sync.read(buffer);
  return {
    width: png.width,
    height: png.height,
    rgb: (x, y) => {
      const i = 4 * (Math.floor(y) * png.width + Math.floor(x));
      return [png.data[i], png.data[i + 1], png.data[i + 2]];
    },
  };
}

// WebGL without a GPU: SwiftShader, Chromium's software Vulkan, under ANGLE. --disable-gpu alone
// falls back to it today; the two flags ask for it by name, so that a Chromium that stops falling
// back on its own (it warns that the automatic fallback is deprecated) still gives WebGL.
const kChromiumArgs = ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'];
const kViewport = { width: 960, height: 600 };

let server = null;
let browser = null;

class Failure extends Error {}
function check(condition, message) {
  if (!condition) throw new Failure(message);
}

/// `boogie view`'s URL, from its one stdout line: the sign that it listens.
function startServer(runDir) {
  return new Promise((resolve, reject) => {
    server = spawn(boogie, ['view', runDir, '--port', '0'], { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
    let err = '';
    server.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/^boogie view: (http:\/\/127\.0\.0\.1:\d+\/)\n/);
      if (m) resolve(m[1]);
    });
    server.stderr.on('data', (d) => { err += d; });
    server.on('exit', (code, signal) => reject(new Failure(`boogie view exited (${code ?? signal}) before its URL: ${err.trim()}`)));
  });
}

function stopServer() {
  return new Promise((resolve) => {
    if (server.exitCode !== null || server.signalCode !== null) {
      resolve({ code: server.exitCode, signal: server.signalCode });
      return;
    }
    server.removeAllListeners('exit');
    server.on('exit', (code, signal) => resolve({ code, signal }));
    server.kill('SIGTERM');
  });
}

const distance = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
const hexRgb = (hex) => [0, 2, 4].map((i) => parseInt(hex.slice(i, i + 2), 16));
const near = (a, b, tol) => a.every((v, i) => Math.abs(v - b[i]) <= tol);

/// Colour statistics of a screenshot: distinct colours, and pixels that are not the background.
function census(png, background) {
  const colours = new Set();
  let robot = 0;
  for (let y = 0; y < png.height; ++y) {
    for (let x = 0; x < png.width; ++x) {
      const c = png.rgb(x, y);
      colours.add((c[0] << 16) | (c[1] << 8) | c[2]);
      if (!near(c, background, 6)) ++robot;
    }
  }
  return { colours: colours.size, notBackground: robot / (png.width * png.height) };
}

function differingFraction(a, b) {
  let n = 0;
  for (let y = 0; y < a.height; ++y) {
    for (let x = 0; x < a.width; ++x) if (!near(a.rgb(x, y), b.rgb(x, y), 8)) ++n;
  }
  return n / (a.width * a.height);
}

/// A user's scrub: the range input set and its 'input' event sent.
async function scrubTo(page, t) {
  await page.$eval('#scrub', (el, value) => {
    el.value = String(value);
    el.dispatchEvent(new Event('input', { bubbles: true }));
  }, t);
}

async function shot(page, name) {
  const file = path.join(workDir, name);
  const buffer = await page.screenshot({ path: file });
  return decodePng(buffer);
}

/// The screenshot's checks at one time; returns the decoded picture and the pose.
async function checkPicture(page, png, label, colours) {
  const pose = await page.evaluate(() => window.boogie.pose());
  const stats = census(png, colours.background);
  // Measured (docs/ARCHITECTURE.md, "The 3D replay"): 4,392 colours, 23.8 % of the pixels not the background.
  check(stats.colours >= 2000, `${label}: the screenshot has ${stats.colours} colours: blank`);
  check(stats.notBackground >= 0.15, `${label}: only ${(100 * stats.notBackground).toFixed(2)}% of the pixels are not the background`);
  // The top-left corner looks above the horizon: background.
  const corner = png.rgb(4, 4);
  check(near(corner, colours.background, 3), `${label}: corner pixel ${corner} is not the background ${colours.background}`);
  // The trunk's centre: its top face, the trunk's colour lit (grey, bright), far from the background.
  const c = await page.evaluate((p) => window.boogie.project(p[0], p[1], p[2]), pose.trunk_m);
  check(c.visible && c.x >= 0 && c.y >= 0 && c.x < png.width && c.y < png.height, `${label}: the trunk's centre projects off the page`);
  const trunk = png.rgb(c.x, c.y);
  const grey = Math.max(...trunk) - Math.min(...trunk) <= 30;
  check(grey && Math.min(...trunk) >= 120, `${label}: the pixel at the trunk's centre (${c.x.toFixed(0)}, ${c.y.toFixed(0)}) is ${trunk}, not the lit trunk`);
  // Every foot in contact that faces the camera (the right legs, 4..6: y < 0 side) is green there.
  let green = 0;
  let expected = 0;
  for (let leg = 3; leg < 6; ++leg) {
    if (!pose.contact[leg]) continue;
    ++expected;
    // The ball's centre is the tibia's end, which the tibia's drawn cylinder may cover; the ball is
    // drawn 1.6 times the 8 mm foot (12.8 mm): its centre, 4 mm and 8 mm below it are all the ball.
    const f = pose.feet_m[leg];
    const isGreen = (c) => c[1] >= 150 && c[1] > c[0] + 60 && c[1] > c[2] + 60;
    let p = null;
    let px = null;
    for (const dz of [0, -0.004, -0.008]) {
      p = await page.evaluate((q) => window.boogie.project(q[0], q[1], q[2]), [f[0], f[1], f[2] + dz]);
      px = png.rgb(p.x, p.y);
      if (isGreen(px)) break;
    }
    if (isGreen(px)) ++green;
    else throw new Failure(`${label}: foot ${leg + 1} is in contact but its pixel (${p.x.toFixed(0)}, ${p.y.toFixed(0)}) is ${px}, not green`);
  }
  check(expected >= 1, `${label}: no right foot in contact: a tripod always has one down, the colour check saw none`);
  console.log(`view_test: ${label}: t = ${pose.t_s.toFixed(3)} s, ${stats.colours} colours, ${(100 * stats.notBackground).toFixed(1)}% not background, ` +
    `corner ${corner}, trunk centre ${trunk}, ${green}/${expected} right feet in contact green, contacts ${pose.contact.map(Number).join('')}`);
  return pose;
}

async function main() {
  fs.rmSync(workDir, { recursive: true, force: true });
  fs.mkdirSync(workDir, { recursive: true });
  const runDir = path.join(workDir, 'run');
  // Commanded on an arc, so that the page also draws the commanded path.
  const walk = spawnSync(boogie, ['walk', '--duration', '2', '--seed', '1', '--command', '0.2,0.4', '--no-plots', '--out', runDir], { encoding: 'utf8' });
  check(walk.status === 0, `boogie walk failed (${walk.status}): ${(walk.stderr || '').trim().split('\n').pop()}`);

  // A missing run: one line naming it, a non-zero exit, no server.
  const missing = spawnSync(boogie, ['view', path.join(workDir, 'no-such-run'), '--port', '0'], { encoding: 'utf8', timeout: 30000 });
  check(missing.status === 1 && missing.stdout === '' && missing.stderr.trim().split('\n').length === 1 && /no such run directory/.test(missing.stderr),
    `boogie view of a missing run: exit ${missing.status}, stderr '${(missing.stderr || '').trim()}'`);

  const url = await startServer(runDir);
  console.log(`view_test: ${url}`);
  browser = await chromium.launch({ executablePath: kChromium, args: kChromiumArgs });
  const page = await browser.newPage({ viewport: kViewport, deviceScaleFactor: 1 });
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') pageErrors.push(m.text()); });
  await page.goto(url);
  await page.waitForFunction(() => window.boogie && (window.boogie.ready || window.boogie.error), null, { timeout: 60000 });
  const error = await page.evaluate(() => window.boogie.error);
  check(!error, `the page failed: ${error}`);
  check(pageErrors.length === 0, `the page logged an error: ${pageErrors[0]}`);
  const info = await page.evaluate(() => ({ frames: window.boogie.frameCount, duration: window.boogie.duration_s,
    background: window.boogie.background }));
  check(info.frames >= 115 && info.frames <= 121, `${info.frames} frames for a 2 s run (measured 118; at most 60 a second)`);
  const colours = { background: hexRgb(info.background) };

  // Pause, as a user: the button.
  await page.click('#play');
  check(!(await page.evaluate(() => window.boogie.playing())), 'the play button did not pause');

  await scrubTo(page, 0.5);
  const a = await shot(page, 'view-t0.5.png');
  const poseA = await checkPicture(page, a, 'at 0.5 s', colours);
  check(Math.abs(poseA.t_s - 0.5) < 0.02, `scrubbed to 0.5 s, the page shows ${poseA.t_s} s`);

  await scrubTo(page, 1.5);
  const b = await shot(page, 'view-t1.5.png');
  const poseB = await checkPicture(page, b, 'at 1.5 s', colours);
  check(Math.abs(poseB.t_s - 1.5) < 0.02, `scrubbed to 1.5 s, the page shows ${poseB.t_s} s`);
  const moved = Math.max(...poseA.feet_m.map((f, i) => distance(f, poseB.feet_m[i])));
  // Measured: a foot moved 289 mm and 9.5 % of the pixels changed.
  check(moved > 0.1, `scrubbing from 0.5 s to 1.5 s moved no foot more than ${moved} m`);
  // The commanded path, drawn whole (dashed): its colour, used by nothing else on the page, is
  // in the picture.
  const planned = await page.evaluate(() => ({ n: window.boogie.commandedPoints, colour: window.boogie.commandedColour }));
  check(planned.n === info.frames, `the commanded path has ${planned.n} points for ${info.frames} frames`);
  const want = hexRgb(planned.colour);
  let seen = 0;
  for (let y = 0; y < a.height; ++y) for (let x = 0; x < a.width; ++x) if (near(a.rgb(x, y), want, 60)) ++seen;
  // Measured: 89 pixels, and 11 with the path not drawn (bluish edges of the legs).
  check(seen >= 40, `only ${seen} pixels of the commanded path's colour ${planned.colour} at 0.5 s`);
  console.log(`view_test: the commanded path: ${planned.n} points, ${seen} pixels of its colour at 0.5 s`);
  const changed = differingFraction(a, b);
  check(changed > 0.03, `scrubbing changed only ${(100 * changed).toFixed(3)}% of the pixels`);
  console.log(`view_test: scrub 0.5 s -> 1.5 s: a foot moved ${(1000 * moved).toFixed(1)} mm, ${(100 * changed).toFixed(2)}% of the pixels changed`);

  // Play at 4x from 0.2 s: the time runs.
  await page.selectOption('#speed', '4');
  await scrubTo(page, 0.2);
  await page.click('#play');
  check(await page.evaluate(() => window.boogie.playing()), 'the play button did not play');
  await page.waitForFunction(() => window.boogie.time() > 0.6, null, { timeout: 30000 });
  const readout = await page.textContent('#time');
  check(/^t = \d+\.\d{3} s \/ \d+\.\d{3} s$/.test(readout), `the time readout reads '${readout}'`);
  console.log(`view_test: play at 4x ran the time from 0.2 s past 0.6 s; the readout says '${readout}'`);

  const end = await stopServer();
  check(end.code === 0, `boogie view ended with ${end.code ?? end.signal} on SIGTERM, not 0`);

  // The terrain: a walk onto 3 cm blocks. The page draws the ground from the run's BOOGIE_WORLD;
  // a block's top, beside the robot, is the high ground's colour, the ground before it the low.
  const stepsDir = path.join(workDir, 'steps');
  const stepsWalk = spawnSync(boogie, ['walk', '--duration', '2', '--seed', '2', '--terrain', 'steps:0.03', '--no-plots', '--out', stepsDir],
    { encoding: 'utf8' });
  check(stepsWalk.status === 0, `boogie walk on steps failed (${stepsWalk.status}): ${(stepsWalk.stderr || '').trim().split('\n').pop()}`);
  await page.goto(await startServer(stepsDir));
  await page.waitForFunction(() => window.boogie && (window.boogie.ready || window.boogie.error), null, { timeout: 60000 });
  check(!(await page.evaluate(() => window.boogie.error)), 'the page of the walk on steps failed');
  const ground = await page.evaluate(async () => {
    const t = (await (await fetch('replay.json')).json()).terrain;
    return { terrain: window.boogie.terrain, grid: t && { nx: t.nx, ny: t.ny, origin: t.origin_m, step: t.step_m, z: t.z_m } };
  });
  check(ground.terrain === 'steps:0.03' && ground.grid, `the page shows terrain '${ground.terrain}', not steps:0.03`);
  await page.click('#play');  // pause at 0
  await scrubTo(page, 0);
  const g = ground.grid;
  const heightAt = (x, y) => g.z[Math.round((y - g.origin[1]) / g.step) * g.nx + Math.round((x - g.origin[0]) / g.step)];
  // In front of the robot, between its front feet and the camera: the first block's top, and the ground before it.
  const y = -0.1;
  let onBlock = null;
  for (let x = 0.36; x < 1.0 && onBlock === null; x += 0.01) if (heightAt(x, y) === 0.03 && heightAt(x + 0.05, y) === 0.03) onBlock = x + 0.02;
  check(onBlock !== null, 'no block top within 1 m of the start in the replay\'s terrain');
  const s = await shot(page, 'view-steps.png');
  const pixelAt = async (x, z) => {
    const p = await page.evaluate((q) => window.boogie.project(q[0], q[1], q[2]), [x, y, z]);
    check(p.visible && p.x >= 0 && p.y >= 0 && p.x < s.width && p.y < s.height, `(${x.toFixed(2)}, ${y}, ${z}) projects off the page: ${JSON.stringify(p)}`);
    return s.rgb(p.x, p.y);
  };
  const top = await pixelAt(onBlock, 0.03);
  const low = await pixelAt(0.3, 0.0);
  const bright = (c) => (c[0] + c[1] + c[2]) / 3;
  // Measured: block top 141, ground 66 (the two colours, lit alike); with no terrain drawn both are the background.
  check(!near(low, colours.background, 6), `the ground before the block is the background ${low}: no terrain drawn`);
  check(bright(top) > bright(low) + 30, `the block's top ${top} is not lighter than the ground before it ${low}`);
  console.log(`view_test: steps:0.03: block top at x = ${onBlock.toFixed(2)} m is ${top}, the ground at 0.3 m is ${low}`);
  await browser.close();
  browser = null;
  const endSteps = await stopServer();
  check(endSteps.code === 0, `boogie view of the steps ended with ${endSteps.code ?? endSteps.signal} on SIGTERM, not 0`);
  console.log(`view_test: passed (${info.frames} frames, screenshots in ${workDir})`);
}

main().then(
  () => process.exit(0),
  async (e) => {
    console.error(`view_test: FAIL: ${e instanceof Failure ? e.message : (e.stack || String(e)).split('\n')[0]}`);
    if (browser) await browser.close().catch(() => {});
    if (server && server.exitCode === null) server.kill('SIGKILL');
    process.exit(1);
  },
);
