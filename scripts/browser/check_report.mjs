// Opens hrc report.html files in headless Chromium and checks the inlined 3-D viewer.
//
// usage: node check_report.mjs --out DIR NAME=REPORT.html [NAME=REPORT.html ...]
//
// For each report: loads it from file:// with "#t=0", waits for the viewer, takes a screenshot of
// the viewer (DIR/viewer_NAME_t0.png), moves it to the last frame (DIR/viewer_NAME_end.png), and
// checks that
//   - the viewer started (WebGL available, no page error),
//   - the canvas is not blank in either frame (enough pixels away from the background colour),
//   - the two frames differ, and differ where the arm moved: around the end effector's
//     projected position at t = 0 and at the end,
//   - play advances the frames, pause holds them, and a mouse drag orbits the view,
//   - the page made no network request: every request other than the report file itself fails
//     the check (and is aborted).
// Exits 1 with a list of failures, 0 when every check passed.
import { chromium } from 'playwright-core';
import { mkdtempSync, mkdirSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const FLAGS = [
  '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
  // WebGL through the software rasteriser (no GPU here).
  '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
];
const BG = [250, 250, 250]; // the viewer's clear colour (0xfafafa)

function parseArgs(argv) {
  const reports = [];
  let out = null;
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === '--out') out = argv[++i];
    else if (argv[i].includes('=')) {
      const [name, file] = argv[i].split('=');
      reports.push({ name, file: resolve(file) });
    } else throw new Error(`unexpected argument ${argv[i]}`);
  }
  if (!out || reports.length === 0) throw new Error('usage: check_report.mjs --out DIR NAME=REPORT.html ...');
  return { out, reports };
}

// Keeps a copy of the WebGL canvas (drawn with preserveDrawingBuffer) in the page, as RGBA bytes.
// (Runs in the page; pixel data stays there, since sending megabytes through the driver is slow.)
function grabCanvas() {
  const c = document.getElementById('hrc-viewer-canvas');
  const o = document.createElement('canvas');
  o.width = c.width;
  o.height = c.height;
  const g = o.getContext('2d');
  g.drawImage(c, 0, 0);
  window.hrcCheckFrames = window.hrcCheckFrames || [];
  window.hrcCheckFrames.push(g.getImageData(0, 0, o.width, o.height));
  return [o.width, o.height, window.hrcCheckFrames.length - 1];
}

// Runs in the page on grabbed frames `ia` and `ib`: the fraction of pixels away from the background
// in each, the fraction that changed, and the fraction that changed in a window of half-width
// `r` px around each of `points` (canvas pixels).
function frameStats({ ia, ib, bg, points, r }) {
  const [a, b] = [window.hrcCheckFrames[ia], window.hrcCheckFrames[ib]];
  const far = (d, i, e) => Math.abs(d[i] - e[0]) + Math.abs(d[i + 1] - e[1]) + Math.abs(d[i + 2] - e[2]) > 24;
  const differ = (i) => far(a.data, i, [b.data[i], b.data[i + 1], b.data[i + 2]]);
  let nb0 = 0;
  let nb1 = 0;
  let diff = 0;
  for (let i = 0; i < a.data.length; i += 4) {
    if (far(a.data, i, bg)) nb0++;
    if (far(b.data, i, bg)) nb1++;
    if (differ(i)) diff++;
  }
  const n = a.width * a.height;
  const around = points.map(([x, y]) => {
    let hit = 0;
    let tot = 0;
    for (let yy = Math.round(y) - r; yy <= Math.round(y) + r; yy++) {
      for (let xx = Math.round(x) - r; xx <= Math.round(x) + r; xx++) {
        if (xx < 0 || yy < 0 || xx >= a.width || yy >= a.height) continue;
        tot++;
        if (differ(4 * (yy * a.width + xx))) hit++;
      }
    }
    return tot ? hit / tot : 0;
  });
  return { nb0: nb0 / n, nb1: nb1 / n, diff: diff / n, around };
}

async function checkReport(r, out) {
  const failures = [];
  const requests = new Set();
  const errors = [];
  const profile = mkdtempSync(join(tmpdir(), 'hrc-chromium-'));
  const url = pathToFileURL(r.file).href;
  const ctx = await chromium.launchPersistentContext(profile, {
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: FLAGS,
    viewport: { width: 1100, height: 1000 },
  });
  try {
    await ctx.route('**/*', (route) => {
      const u = route.request().url();
      requests.add(u);
      return u.split('#')[0] === url ? route.continue() : route.abort();
    });
    ctx.on('request', (q) => requests.add(q.url()));
    const page = ctx.pages()[0] || (await ctx.newPage());
    page.on('websocket', (ws) => requests.add(ws.url()));
    page.on('pageerror', (e) => errors.push(String(e)));
    await page.goto(url + '#t=0', { waitUntil: 'load' });
    await page.waitForFunction(() => window.hrcViewer !== undefined, null, { timeout: 30000 });
    const state = await page.evaluate(() => ({ ...window.hrcViewer }));
    if (!state.ready) {
      failures.push(`viewer did not start: ${state.error}`);
      return { failures };
    }
    const fig = page.locator('#hrc-viewer');
    await fig.scrollIntoViewIfNeeded();
    const shot0 = join(out, `viewer_${r.name}_t0.png`);
    await fig.screenshot({ path: shot0 });
    const [w, h] = await page.evaluate(grabCanvas);
    const box0 = await page.evaluate(() => window.hrcViewer.screenBox(0));
    await page.evaluate(() => window.hrcViewer.setTime(window.hrcViewer.tEnd));
    const last = await page.evaluate(() => window.hrcViewer.frame());
    const shot1 = join(out, `viewer_${r.name}_end.png`);
    await fig.screenshot({ path: shot1 });
    await page.evaluate(grabCanvas);
    const box1 = await page.evaluate((k) => window.hrcViewer.screenBox(k), last);
    const tip = await page.evaluate((k) => [window.hrcViewer.tipPixel(0), window.hrcViewer.tipPixel(k)], last);

    const win = Math.max(4, Math.round(w / 160));
    const { nb0, nb1, diff, around } = await page.evaluate(frameStats, { ia: 0, ib: 1, bg: BG, points: tip, r: win });
    const [atStart, atEnd] = around;
    console.log(`${r.name}: ${state.frames} frames, t_end = ${state.tEnd} s; canvas ${w}x${h}; ` +
      `drawn pixels ${(100 * nb0).toFixed(1)} % (t = 0), ${(100 * nb1).toFixed(1)} % (end); ` +
      `changed ${(100 * diff).toFixed(2)} %; around the end effector at t = 0: ${(100 * atStart).toFixed(0)} % ` +
      `changed, at the end: ${(100 * atEnd).toFixed(0)} %; arm box t = 0 ${box0.map(Math.round)}, ` +
      `end ${box1.map(Math.round)}; screenshots ${shot0}, ${shot1}`);
    // The controls: play advances the frames, pause holds them, a drag orbits the camera.
    await page.evaluate(() => window.hrcViewer.setFrame(0));
    await page.click('#hrc-viewer-play');
    await page.waitForTimeout(1000);
    await page.click('#hrc-viewer-play');
    const played = await page.evaluate(() => window.hrcViewer.frame());
    await page.waitForTimeout(400);
    const held = await page.evaluate(() => window.hrcViewer.frame());
    const [, , ia] = await page.evaluate(grabCanvas);
    const cb = await page.locator('#hrc-viewer-canvas').boundingBox();
    await page.mouse.move(cb.x + cb.width / 2, cb.y + cb.height / 2);
    await page.mouse.down();
    await page.mouse.move(cb.x + cb.width / 2 + 160, cb.y + cb.height / 2 + 40, { steps: 8 });
    await page.mouse.up();
    const [, , ib] = await page.evaluate(grabCanvas);
    const orbit = (await page.evaluate(frameStats, { ia, ib, bg: BG, points: [], r: 0 })).diff;
    console.log(`${r.name}: play for 1 s reached frame ${played}, paused at ${held}; a drag changed ` +
      `${(100 * orbit).toFixed(1)} % of the canvas`);
    if (!(played > 0)) failures.push('play did not advance the frames');
    if (held !== played) failures.push(`pause did not hold the frame (${played} → ${held})`);
    if (orbit < 0.005) failures.push(`dragging did not orbit the view (${(100 * orbit).toFixed(2)} % changed)`);
    if (last !== state.frames - 1) failures.push(`setTime(tEnd) went to frame ${last}, not ${state.frames - 1}`);
    if (nb0 < 0.01) failures.push(`canvas nearly blank at t = 0 (${(100 * nb0).toFixed(2)} % drawn)`);
    if (nb1 < 0.01) failures.push(`canvas nearly blank at the end (${(100 * nb1).toFixed(2)} % drawn)`);
    if (diff < 0.002) failures.push(`the frames at t = 0 and at the end hardly differ (${(100 * diff).toFixed(3)} %)`);
    if (atStart < 0.2) failures.push(`no change around the end effector's start position (${(100 * atStart).toFixed(0)} %)`);
    if (atEnd < 0.2) failures.push(`no change around the end effector's end position (${(100 * atEnd).toFixed(0)} %)`);
  } finally {
    await ctx.close();
    rmSync(profile, { recursive: true, force: true });
  }
  const other = [...requests].filter((u) => u.split('#')[0] !== url);
  if (other.length) failures.push(`network requests: ${other.join(', ')}`);
  if (errors.length) failures.push(`page errors: ${errors.join('; ')}`);
  console.log(`${r.name}: requests: ${[...requests].map((u) => u.split('#')[0] === url ? 'the report (file://)' : u).join(', ')}`);
  return { failures };
}

const { out, reports } = parseArgs(process.argv.slice(2));
mkdirSync(out, { recursive: true });
let failed = 0;
for (const r of reports) {
  const { failures } = await checkReport(r, out);
  for (const f of failures) console.error(`FAIL ${r.name}: ${f}`);
  failed += failures.length ? 1 : 0;
}
console.log(`browser: ${reports.length - failed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
