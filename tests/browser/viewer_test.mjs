// End-to-end test of the browser viewer: the real `seabed serve` and a real
// headless Chromium (Debian's, driven by playwright-core, WebGL through
// SwiftShader). Checks, each with its own time limit (docs/viewer.md lists
// them): the arm is drawn; the scenario picker loads table_contact and the
// contact-mode badge turns on; the threshold slider reaches GET /api/params;
// dragging a link pushes the arm off its unpushed path; compare mode; pause,
// step and resume; two pages stay in step; a refused value snaps back;
// --token; replay of a seabed run timeseries.csv; reconnection after a
// server restart.
// A console error or an uncaught exception on a page fails the test.
//
// node viewer_test.mjs --seabed PATH --source-root DIR --artifacts DIR
// Exit 0: passed, 1: failed, 77: skipped (no Chromium; with CI set a missing
// Chromium fails instead: CI must not lose the test unseen).
// Waits are for conditions (a frame drawn, an ack, the simulated time), never
// fixed sleeps; each check's time limit is multiplied by SEABED_TEST_TIME_SCALE
// (the sanitizer build sets it: its server is several times slower).

import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import net from 'node:net';
import path from 'node:path';

const kSkip = 77;
const kTimeScale = Math.max(1, Number(process.env.SEABED_TEST_TIME_SCALE) || 1);
const kTotalTimeout_ms = 400000 * kTimeScale;
const kCi = !!process.env.CI && !/^(0|false|no)$/i.test(process.env.CI);

function argument(name, fallback) {
  const i = process.argv.indexOf(`--${name}`);
  if (i >= 0 && i + 1 < process.argv.length) return process.argv[i + 1];
  if (fallback !== undefined) return fallback;
  console.error(`viewer_test: missing --${name}`);
  process.exit(2);
}

const seabed = argument('seabed');
const sourceRoot = argument('source-root');
const artifacts = argument('artifacts');
const chromiumPath = process.env.SEABED_CHROMIUM || '/usr/bin/chromium';

if (!fs.existsSync(chromiumPath)) {
  const why = `no Chromium at ${chromiumPath} (scripts/bootstrap.sh installs Debian's chromium; ` +
    'SEABED_CHROMIUM chooses another)';
  if (kCi) {
    console.log(`FAIL: ${why}; with CI set the viewer test may not be skipped`);
    process.exit(1);
  }
  console.log(`SKIP: ${why}`);
  process.exit(kSkip);
}
let chromium;
try {
  ({ chromium } = createRequire(path.join(sourceRoot, 'web', 'package.json'))('playwright-core'));
} catch (e) {
  console.error(`FAIL: playwright-core not found in ${sourceRoot}/web/node_modules: run scripts/bootstrap.sh (${e.message})`);
  process.exit(1);
}
fs.mkdirSync(artifacts, { recursive: true });

// --- the server ---

function portIsFree(port) {
  return new Promise((resolve) => {
    const s = net.createServer();
    s.once('error', () => resolve(false));
    s.listen(port, '127.0.0.1', () => s.close(() => resolve(true)));
  });
}

// Two free neighbouring ports: HTTP and the WebSocket.
async function freePorts() {
  for (let attempt = 0; attempt < 50; ++attempt) {
    const port = await new Promise((resolve) => {
      const s = net.createServer();
      s.listen(0, '127.0.0.1', () => {
        const p = s.address().port;
        s.close(() => resolve(p));
      });
    });
    if (port < 65535 && await portIsFree(port + 1)) return [port, port + 1];
  }
  throw new Error('found no two free neighbouring ports');
}

let server = null; // the main server; others come and go in `servers`
const servers = new Set();
const serverLog = [];

function stopServers() {
  for (const s of servers) if (s.exitCode === null && s.signalCode === null) s.kill('SIGKILL');
}
process.on('exit', stopServers);
for (const signal of ['SIGINT', 'SIGTERM']) {
  process.on(signal, () => {
    stopServers();
    process.exit(1);
  });
}

// Starts `seabed serve SCENARIO` on the given or two free ports, with extra
// arguments; resolves when /healthz answers. Its output goes to LOGNAME.
async function startServer(scenario, { ports = null, extra = [], logName = 'server.log', append = false } = {}) {
  const [httpPort, wsPort] = ports || await freePorts();
  const args = ['serve', scenario, '--port', String(httpPort), '--ws-port', String(wsPort), ...extra];
  const child = spawn(seabed, args, { cwd: sourceRoot, stdio: ['ignore', 'pipe', 'pipe'] });
  servers.add(child);
  child.on('exit', () => servers.delete(child));
  const logFile = fs.createWriteStream(path.join(artifacts, logName), { flags: append ? 'a' : 'w' });
  for (const stream of [child.stdout, child.stderr]) {
    stream.on('data', (d) => {
      logFile.write(d);
      serverLog.push(...d.toString().split('\n').filter(Boolean));
      if (serverLog.length > 40) serverLog.splice(0, serverLog.length - 40);
    });
  }
  const base = `http://127.0.0.1:${httpPort}`;
  child.ports = [httpPort, wsPort];
  child.base = base;
  const token = extra.includes('--token') ? `?token=${extra[extra.indexOf('--token') + 1]}` : '';
  const deadline = Date.now() + 15000 * kTimeScale;
  while (Date.now() < deadline) {
    if (child.exitCode !== null) throw new Error(`seabed ${args.join(' ')} exited with ${child.exitCode}`);
    try {
      const r = await fetch(`${base}/healthz${token}`);
      if (r.ok) return child;
    } catch (e) {
      // not listening yet
    }
    await new Promise((r) => setTimeout(r, 100));
  }
  throw new Error(`seabed ${args.join(' ')}: no answer on ${base}/healthz within ${15 * kTimeScale} s`);
}

// --- helpers ---

// Time limits are for an unloaded machine and the release build; both helpers
// stretch them by kTimeScale.
async function withTimeout(ms, what, promise) {
  ms *= kTimeScale;
  let timer;
  const timeout = new Promise((_, reject) => {
    timer = setTimeout(() => reject(new Error(`timed out after ${ms / 1000} s: ${what}`)), ms);
  });
  try {
    return await Promise.race([promise, timeout]);
  } finally {
    clearTimeout(timer);
  }
}

// Polls fn until it returns a truthy value; throws `what` on timeout.
async function until(ms, what, fn, interval = 100) {
  ms *= kTimeScale;
  const deadline = Date.now() + ms;
  let last;
  while (Date.now() < deadline) {
    last = await fn();
    if (last) return last;
    await new Promise((r) => setTimeout(r, interval));
  }
  throw new Error(`${what} (waited ${ms / 1000} s)`);
}

// Waits until the page has drawn `n` more frames of its render loop.
async function framesDrawn(page, n = 2) {
  const start = await page.evaluate(() => window.seabedViewer.scene.frameCount);
  await until(5000, `the page drew no ${n} new frames`,
    () => page.evaluate((k) => window.seabedViewer.scene.frameCount >= k, start + n), 20);
}

// The state frame the server publishes after a no-op command (a pause while
// paused): what the simulation stands at once the server has looked again.
async function stateAfterARoundTrip(page) {
  await page.evaluate(() => { window.seabedViewer.stateBefore = window.seabedViewer.state; });
  await page.evaluate(() => window.seabedViewer.connection.command('pause'));
  return until(5000, 'no state frame after a pause while paused', () => page.evaluate(() =>
    (window.seabedViewer.state !== window.seabedViewer.stateBefore ? window.seabedViewer.state : null)), 20);
}

const consoleErrors = [];
// While the server is down on purpose, the browser logs its failed
// connection attempts as console errors: those only are expected then.
let serverDownOnPurpose = false;
const kConnectionRefused = /ERR_CONNECTION_REFUSED|WebSocket connection to .* failed|Failed to fetch/;

async function openViewer(browser, url, name) {
  const page = await browser.newPage({ viewport: { width: 1400, height: 850 } });
  page.on('console', (m) => {
    if (m.type() !== 'error') return;
    if (serverDownOnPurpose && kConnectionRefused.test(m.text())) return;
    consoleErrors.push(`${name}: console error: ${m.text()}`);
  });
  page.on('pageerror', (e) => consoleErrors.push(`${name}: uncaught: ${e.message}`));
  await page.goto(url);
  await until(40000, `${name}: the viewer did not load the arm and receive a state frame`,
    () => page.evaluate(() => !!(window.seabedViewer && window.seabedViewer.ready &&
      window.seabedViewer.state && window.seabedViewer.scene.frameCount > 3)));
  return page;
}

// Pixel statistics of a PNG, decoded by the browser itself.
function pngStats(page, png, other) {
  return page.evaluate(async ([a, b]) => {
    async function pixels(b64) {
      const blob = await (await fetch(`data:image/png;base64,${b64}`)).blob();
      const bitmap = await createImageBitmap(blob);
      const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
      const ctx = canvas.getContext('2d');
      ctx.drawImage(bitmap, 0, 0);
      return ctx.getImageData(0, 0, bitmap.width, bitmap.height).data;
    }
    const p = await pixels(a);
    let sum = 0;
    let sum2 = 0;
    for (let i = 0; i < p.length; i += 4) {
      const lum = 0.299 * p[i] + 0.587 * p[i + 1] + 0.114 * p[i + 2];
      sum += lum;
      sum2 += lum * lum;
    }
    const n = p.length / 4;
    const result = { stddev: Math.sqrt(Math.max(0, sum2 / n - (sum / n) ** 2)), differing: 0 };
    if (b) {
      const q = await pixels(b);
      for (let i = 0; i < p.length && i < q.length; i += 4) {
        const d = Math.abs(p[i] - q[i]) + Math.abs(p[i + 1] - q[i + 1]) + Math.abs(p[i + 2] - q[i + 2]);
        if (d > 30) result.differing++;
      }
    }
    return result;
  }, [png.toString('base64'), other ? other.toString('base64') : null]);
}

async function getParams(base) {
  const r = await fetch(`${base}/api/params`);
  if (!r.ok) throw new Error(`GET /api/params: HTTP ${r.status}`);
  return (await r.json()).params;
}

async function postParams(base, body) {
  const r = await fetch(`${base}/api/params`, {
    method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body),
  });
  if (!r.ok) throw new Error(`POST /api/params ${JSON.stringify(body)}: HTTP ${r.status} ${await r.text()}`);
  return r.json();
}

// Clicks a lil-gui slider at a fraction of its width; returns the value the
// viewer then shows for that parameter (after the server's ack).
async function clickSlider(page, paramPath, fraction) {
  await page.bringToFront();
  const before = await page.evaluate((p) => window.seabedViewer.controls.value(p), paramPath);
  const slider = page.locator(`[data-path="${paramPath}"] .lil-slider`);
  const box = await slider.boundingBox();
  if (!box) throw new Error(`no lil-gui slider for ${paramPath}`);
  await page.mouse.click(box.x + fraction * box.width, box.y + box.height / 2);
  return until(5000, `${paramPath}: the slider did not move from ${before}, or the viewer got no ack for it`,
    () => page.evaluate(([p, old]) => {
      const c = window.seabedViewer.controls.params.get(p);
      const shown = window.seabedViewer.controls.value(p);
      return c && !c.pending && shown !== old ? { before: old, shown, confirmed: c.confirmed } : null;
    }, [paramPath, before]));
}

// Frames {t, q} of the page's live stream while fn runs, from a reset on.
async function recordRun(page, until_s, during) {
  await page.evaluate(() => {
    const v = window.seabedViewer;
    v.recorded = [];
    v.recording = true;
    const c = v.connection;
    if (!c.recordHook) {
      c.recordHook = true;
      const handler = c.handlers.message;
      c.handlers.message = (msg) => {
        if (msg.type === 'state' && v.recording) v.recorded.push({ t: msg.t, q: msg.q, push: msg.push });
        handler(msg);
      };
    }
  });
  await page.evaluate(() => window.seabedViewer.connection.command('reset'));
  // Frames after the reset: time restarts near zero.
  await until(5000, 'no state after the reset started again near t = 0',
    () => page.evaluate(() => {
      const r = window.seabedViewer.recorded;
      const k = r.findIndex((f, i) => i > 0 ? f.t < r[i - 1].t : f.t < 0.2);
      if (k < 0) return false;
      window.seabedViewer.recorded = r.slice(k);
      return true;
    }));
  if (during) await during();
  await until(30000, `the run did not reach t = ${until_s} s`,
    () => page.evaluate((tEnd) => {
      const r = window.seabedViewer.recorded;
      return r.length && r[r.length - 1].t >= tEnd;
    }, until_s));
  return page.evaluate(() => {
    window.seabedViewer.recording = false;
    return window.seabedViewer.recorded;
  });
}

// The largest joint difference between a run and a reference run at the
// run's frame times (the reference interpolated linearly between its frames;
// the two runs stream frames at different control periods).
function maxDeviation(reference, run, tFrom, tTo) {
  let worst = 0;
  let j = 0;
  for (const f of run) {
    if (f.t < tFrom || f.t > tTo) continue;
    while (j + 1 < reference.length && reference[j + 1].t <= f.t) j++;
    const a = reference[j];
    const b = reference[j + 1];
    if (!b || a.t > f.t || b.t - a.t > 0.1 || b.t === a.t) continue;
    const w = (f.t - a.t) / (b.t - a.t);
    for (let i = 0; i < f.q.length; ++i) {
      worst = Math.max(worst, Math.abs(f.q[i] - (a.q[i] + w * (b.q[i] - a.q[i]))));
    }
  }
  return worst;
}

// --- the checks ---

const results = [];

async function check(name, ms, fn) {
  const t0 = Date.now();
  try {
    const detail = await withTimeout(ms, name, fn());
    results.push({ name, ok: true });
    console.log(`ok - ${name} (${((Date.now() - t0) / 1000).toFixed(1)} s)${detail ? ': ' + detail : ''}`);
  } catch (e) {
    results.push({ name, ok: false });
    console.log(`FAIL - ${name} (${((Date.now() - t0) / 1000).toFixed(1)} s): ${e.message}`);
  }
}

async function main() {
  const t0 = Date.now();
  server = await startServer('assets/scenarios/pick.json');
  const base = server.base;
  console.log(`seabed serve at ${base}`);
  const browser = await chromium.launch({
    executablePath: chromiumPath,
    headless: true,
    args: ['--no-sandbox', '--disable-background-networking', '--disable-component-update', '--disable-sync',
      '--no-first-run', '--disable-default-apps', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  let page = null;
  try {
    await check('the page draws the arm', 45000, async () => {
      page = await openViewer(browser, `${base}/`, 'page 1');
      const canvas = page.locator('#canvas-host canvas');
      const withArm = await canvas.screenshot();
      await page.screenshot({ path: path.join(artifacts, 'viewer.png') });
      await page.evaluate(() => { window.seabedViewer.scene.robot.visible = false; });
      await framesDrawn(page, 3);
      const withoutArm = await canvas.screenshot();
      await page.evaluate(() => { window.seabedViewer.scene.robot.visible = true; });
      const stats = await pngStats(page, withArm, withoutArm);
      // A blank canvas has a luminance deviation of 0; the scene's grid and
      // objects alone give a few grey levels. The arm covers thousands of
      // pixels at this viewport; 500 leaves room for any pose.
      if (stats.stddev < 3) throw new Error(`the canvas looks blank (luminance std dev ${stats.stddev.toFixed(2)})`);
      if (stats.differing < 500) throw new Error(`hiding the arm changed only ${stats.differing} pixels: the arm is not drawn`);
      return `luminance std dev ${stats.stddev.toFixed(1)}, ${stats.differing} pixels are the arm; screenshot ${path.join(artifacts, 'viewer.png')}`;
    });
    if (!page) throw new Error('the page did not load: the other checks need it');

    await check('table_contact from the scenario picker enters contact mode', 45000, async () => {
      const select = page.locator('[data-path="scenario"] select');
      const options = await select.locator('option').allTextContents();
      const label = options.find((o) => /^table_contact\b/.test(o));
      if (!label) throw new Error(`the scenario picker has no table_contact (options: ${options.join(', ')})`);
      await select.selectOption({ label });
      await until(10000, 'no hello for table_contact after picking it',
        () => page.evaluate(() => window.seabedViewer.hello.scenario.name === 'table_contact'));
      await postParams(base, { 'server.time_scale': 3 });
      await until(5000, 'the time-scale control did not follow the params broadcast to 3',
        () => page.evaluate(() => window.seabedViewer.controls.value('server.time_scale') === 3));
      const seen = await until(30000, 'the #contact-mode badge did not turn on', () => page.evaluate(() => {
        const badge = document.getElementById('contact-mode');
        return badge.className.split(' ').includes('on')
          ? { text: badge.textContent, t: window.seabedViewer.state.t } : null;
      }), 20);
      await page.screenshot({ path: path.join(artifacts, 'contact_mode.png') });
      return `badge "${seen.text}" at t = ${seen.t.toFixed(2)} s`;
    });

    await check('the threshold slider sets control.contact_threshold_N', 15000, async () => {
      const p = 'control.contact_threshold_N';
      const before = (await getParams(base))[p];
      const { shown, confirmed } = await clickSlider(page, p, 0.7);
      if (shown !== confirmed) throw new Error(`the slider shows ${shown}, the server confirmed ${confirmed}`);
      const after = await until(5000, `GET /api/params did not report ${shown}`,
        async () => { const v = (await getParams(base))[p]; return v === shown ? v : null; });
      await postParams(base, { [p]: before });
      return `${before} N -> ${after} N`;
    });

    await check('dragging a link pushes the arm off its unpushed path', 90000, async () => {
      const tEnd = 3.0;
      const reference = await recordRun(page, tEnd);
      const repeat = await recordRun(page, tEnd);
      let pushes = 0;
      let tGrab = null;
      const pushed = await recordRun(page, tEnd, async () => {
        await until(5000, 'the run did not reach t = 0.3 s', () =>
          page.evaluate(() => window.seabedViewer.state.t >= 0.3));
        // Grabbed while paused: the thin link does not slip away between
        // finding it on the screen and pressing the button.
        const paused = await page.evaluate(() => window.seabedViewer.connection.command('pause'));
        tGrab = paused.t;
        // The frames sent before the pause are drawn once the page shows the paused state.
        await until(5000, 'the page did not show the paused state', () =>
          page.evaluate(() => window.seabedViewer.state.paused));
        await framesDrawn(page, 2);
        const at = await page.evaluate(() => window.seabedViewer.linkScreenPoint('link3'));
        if (!at) throw new Error('link3 is not on the screen');
        const hit = await page.evaluate(([x, y]) => {
          const h = window.seabedViewer.scene.pick(x, y);
          return h ? h.link.urdfName : null;
        }, [at.x, at.y]);
        if (hit !== 'link3') throw new Error(`the middle of link3 on the screen picks ${hit}`);
        await page.mouse.move(at.x, at.y);
        await page.mouse.down();
        // 60 px on the screen: some 10 cm of drag, 15 N at the default gain.
        for (let i = 1; i <= 10; ++i) await page.mouse.move(at.x + 6 * i, at.y - 2 * i);
        const grabbed = await page.evaluate(() => !!window.seabedViewer.push.drag);
        await page.evaluate(() => window.seabedViewer.connection.command('resume'));
        if (!grabbed) throw new Error('pressing the button on link3 did not grab it');
        // Held for 0.5 s of simulated time, however fast the server runs.
        while (await page.evaluate((t) => window.seabedViewer.state.t < t + 0.5, tGrab)) {
          await page.mouse.move(at.x + 60, at.y - 20 + (pushes++ % 2));
          await framesDrawn(page, 1);
        }
        await page.screenshot({ path: path.join(artifacts, 'push.png') });
        await page.mouse.up();
      });
      const withPush = pushed.filter((f) => f.push);
      if (!withPush.length) throw new Error('no state frame reported the push: the server did not apply it');
      if (withPush.some((f) => f.push.body !== 'link3')) throw new Error(`the push went to ${withPush[0].push.body}`);
      // Compared from the grab on: before it the runs are the same run.
      const noise = maxDeviation(reference, repeat, tGrab, tEnd);
      const deviation = maxDeviation(reference, pushed, tGrab, tEnd);
      // Unpushed, the run repeats itself (fixed step, deterministic: noise is
      // what the two unpushed runs differ by). A push of tens of N on the soft
      // arm moves it by tenths of a radian; 0.02 rad is ~1 cm at the tool.
      const tolerance_rad = Math.max(0.02, 5 * noise);
      if (deviation < tolerance_rad) {
        throw new Error(`the pushed run differs from the unpushed one by only ${deviation.toFixed(4)} rad ` +
          `(needs ${tolerance_rad.toFixed(4)}; two unpushed runs differ by ${noise.toFixed(4)} rad)`);
      }
      const last = withPush[withPush.length - 1].push.force;
      return `grabbed at t = ${tGrab.toFixed(2)} s; max joint deviation ${deviation.toFixed(3)} rad (two unpushed runs: ${noise.toExponential(1)} rad); ${withPush.length} frames with a push, ` +
        `force [${last.map((x) => x.toFixed(1)).join(', ')}] N`;
    });

    await check('compare mode draws the second world\'s arm and series', 20000, async () => {
      const box = page.locator('[data-path="compare"] input');
      await box.check();
      const other = await until(10000, 'no state with a compare world after ticking compare', () => page.evaluate(() => {
        const v = window.seabedViewer;
        const c = v.state.compare;
        return c && c.q && v.scene.compareRobot.visible && v.plots.compare ? c.controller : null;
      }));
      // The translucent arm stands at the compare world's joint angles.
      const mismatch = await page.evaluate(() => {
        const v = window.seabedViewer;
        const q = v.state.compare.q;
        return Math.max(...v.hello.joints.map((j, i) => Math.abs(v.scene.compareRobot.joints[j].angle - q[i])));
      });
      if (mismatch > 1e-9) throw new Error(`the compare arm is ${mismatch} rad off the compare world's q`);
      await page.screenshot({ path: path.join(artifacts, 'compare.png') });
      await box.uncheck();
      await until(10000, 'the compare arm stayed after unticking compare', () => page.evaluate(() =>
        !window.seabedViewer.state.compare && !window.seabedViewer.scene.compareRobot.visible));
      return `second world with the ${other} controller, then off again`;
    });

    await check('pause, step and resume from the panel', 15000, async () => {
      const button = (name) => page.locator(`[data-path="command.${name}"] button`);
      await button('pause').click();
      const paused = await until(5000, 'the state did not report paused after "pause"',
        () => page.evaluate(() => (window.seabedViewer.state.paused ? window.seabedViewer.state : null)));
      const still = await stateAfterARoundTrip(page);
      if (still.periods !== paused.periods) throw new Error(`paused, yet the run went on from ${paused.periods} to ${still.periods} periods`);
      await button('step').click();
      // The panel steps 10 control periods; the run then stands still again.
      await until(5000, 'the state did not advance by 10 periods after "step"', () => page.evaluate((n) =>
        window.seabedViewer.state.periods >= n + 10, still.periods));
      const stepped = await stateAfterARoundTrip(page);
      if (stepped.periods - still.periods !== 10) throw new Error(`"step" advanced ${stepped.periods - still.periods} periods, not 10`);
      await button('resume').click();
      await until(5000, 'the state still reports paused after "resume"',
        () => page.evaluate(() => !window.seabedViewer.state.paused));
      return `paused at ${still.periods} periods, stepped to ${stepped.periods}, resumed`;
    });

    await check('record, stop and download the recording as CSV', 20000, async () => {
      const button = (name) => page.locator(`[data-path="command.${name}"] button`);
      const t0 = await page.evaluate(() => window.seabedViewer.state.t);
      await button('record_start').click();
      await until(10000, 'the run did not go on by 0.5 s after "start recording"',
        () => page.evaluate((t) => window.seabedViewer.state.t > t + 0.5, t0));
      await button('record_stop').click();
      await until(5000, 'no "recording stopped" after "stop recording"',
        () => page.evaluate(() => document.getElementById('message').textContent.includes('recording stopped')));
      const [download] = await Promise.all([page.waitForEvent('download'), button('download').click()]);
      const file = path.join(artifacts, 'recording.csv');
      await download.saveAs(file);
      const lines = fs.readFileSync(file, 'utf8').trim().split('\n');
      const header = lines[0].split(',');
      for (const column of ['t_s', 'q1_rad', 'tau_m1_Nm', 'f_ext_hat_x_N', 'tool_x_m', 'contact_mode']) {
        if (!header.includes(column)) throw new Error(`the downloaded CSV has no ${column} column: ${lines[0].slice(0, 120)}`);
      }
      const ts = lines.slice(1).map((l) => Number(l.split(',')[0]));
      // Every 10th control period of 1 ms: one row per 10 ms of simulated time.
      const span_s = ts[ts.length - 1] - ts[0];
      if (span_s < 0.3) throw new Error(`the downloaded CSV spans ${span_s.toFixed(3)} s, not the 0.5 s recorded`);
      if (Math.abs(ts.length - 1 - span_s / 0.01) > 2) {
        throw new Error(`the downloaded CSV has ${ts.length} rows over ${span_s.toFixed(3)} s, not one per 10 ms`);
      }
      return `${ts.length} rows over ${span_s.toFixed(2)} s of simulated time (${file})`;
    });

    await check('a change in one page shows in another', 50000, async () => {
      const other = await openViewer(browser, `${base}/`, 'page 2');
      const p = 'control.contact_hysteresis_N';
      // 0.1 of 0..20 N: 2 N, under the scenario's 4 N threshold (the release
      // level, threshold - hysteresis, must stay positive).
      const { before, shown } = await clickSlider(page, p, 0.1);
      await until(5000, `page 2 does not show ${p} = ${shown}`,
        () => other.evaluate(([path, v]) => window.seabedViewer.controls.value(path) === v, [p, shown]));
      const text = await other.locator(`[data-path="${p}"] input`).inputValue();
      if (Number(text) !== shown) throw new Error(`page 2's number box shows ${text}, not ${shown}`);
      await other.close();
      return `${p}: ${before} -> ${shown} in both`;
    });

    await check('a refused value snaps back and shows the server\'s reason', 15000, async () => {
      const p = 'control.contact_hysteresis_N';
      const before = (await getParams(base))[p];
      const threshold = (await getParams(base))['control.contact_threshold_N'];
      // 0.6 of 0..20 N: 12 N, above the 4 N threshold: no release level is left.
      const box = await page.locator(`[data-path="${p}"] .lil-slider`).boundingBox();
      await page.mouse.click(box.x + 0.6 * box.width, box.y + box.height / 2);
      const message = page.locator('#message');
      await until(5000, 'no error message appeared for the refused value',
        async () => (await message.isVisible()) && (await message.getAttribute('class')).split(' ').length === 1);
      const text = await message.textContent();
      const shown = await until(5000, `the slider did not snap back to ${before}`,
        () => page.evaluate(([q, b]) => {
          const c = window.seabedViewer.controls.params.get(q);
          return !c.pending && window.seabedViewer.controls.value(q) === b ? { v: b } : null;
        }, [p, before]));
      const after = (await getParams(base))[p];
      if (after !== before) throw new Error(`GET /api/params has ${after}, not the unchanged ${before}`);
      return `12 N with a ${threshold} N threshold: back to ${shown.v} N, "${text}"`;
    });

    await check('with --token the page passes ?token= on to every request', 50000, async () => {
      const token = 'viewer-test-token';
      const guarded = await startServer('assets/scenarios/pick.json', { extra: ['--token', token], logName: 'server_token.log' });
      try {
        const refused = await fetch(`${guarded.base}/api/info`);
        if (refused.status !== 401) throw new Error(`GET /api/info without the token: HTTP ${refused.status}, not 401`);
        const tokenPage = await openViewer(browser, `${guarded.base}/?token=${token}`, 'token page');
        await tokenPage.close();
      } finally {
        guarded.kill('SIGKILL');
      }
      return 'the viewer loaded the arm and got state frames; without the token the API answers 401';
    });

    await check('a timeseries.csv of seabed run replays with the slider', 60000, async () => {
      const out = path.join(artifacts, 'run_table_contact');
      // 3 s: table_contact enters contact mode at about 2.4 s.
      const run = spawn(seabed, ['run', 'assets/scenarios/table_contact.json', '--out', out, '--csv-every', '10',
        '--set', 'duration_s=3'],
        { cwd: sourceRoot, stdio: 'ignore' });
      const code = await new Promise((resolve) => run.on('exit', resolve));
      if (code !== 0) throw new Error(`seabed run table_contact exited with ${code}`);
      const csv = path.join(out, 'timeseries.csv');
      const lines = fs.readFileSync(csv, 'utf8').trim().split('\n');
      const header = lines[0].split(',');
      const rows = lines.slice(1).map((l) => l.split(',').map(Number));
      const col = (name) => {
        const i = header.indexOf(name);
        if (i < 0) throw new Error(`${csv} has no column ${name}`);
        return i;
      };
      const modeCol = col('contact_mode');
      const inContact = rows.findIndex((r) => r[modeCol] === 1);
      if (inContact < 0) throw new Error(`${csv}: the run never entered contact mode`);
      await page.setInputFiles('#replay-file', csv);
      const slider = page.locator('#replay-slider');
      await until(5000, 'the replay slider did not cover the file\'s rows',
        async () => Number(await slider.getAttribute('max')) === rows.length - 1);
      const shownAt = async (k) => {
        await slider.fill(String(k));
        return page.evaluate(() => {
          const v = window.seabedViewer;
          return {
            q: v.hello.joints.map((j) => v.scene.robot.joints[j].angle),
            badge: document.getElementById('contact-mode').className,
            time: document.getElementById('replay-time').textContent,
          };
        });
      };
      // The arm shows the row's joint angles (to the CSV's printed digits).
      const expectRow = (k, shown) => {
        for (let j = 0; j < shown.q.length; ++j) {
          const want = rows[k][col(`q${j + 1}_rad`)];
          if (Math.abs(shown.q[j] - want) > 1e-9) {
            throw new Error(`row ${k}: joint ${j + 1} shows ${shown.q[j]}, the file has ${want}`);
          }
        }
        const t = rows[k][col('t_s')].toFixed(3);
        if (!shown.time.includes(`t = ${t} s`)) throw new Error(`row ${k}: the replay bar says "${shown.time}", not t = ${t} s`);
      };
      const during = await shownAt(inContact);
      expectRow(inContact, during);
      if (!during.badge.split(' ').includes('on')) throw new Error(`at row ${inContact} (contact mode in the file) the badge is "${during.badge}"`);
      await page.screenshot({ path: path.join(artifacts, 'replay.png') });
      const start = await shownAt(0);
      expectRow(0, start);
      if (start.badge.split(' ').includes('on')) throw new Error('at row 0 the badge still shows contact mode');
      await page.locator('#replay-exit').click();
      await until(5000, 'the viewer did not return to the live stream after "back to live"',
        () => page.evaluate(() => !window.seabedViewer.replay.active));
      return `${rows.length} rows; contact mode from t = ${rows[inContact][col('t_s')]} s shown at the slider`;
    });

    await check('the page reconnects when the server restarts', 30000, async () => {
      const ports = server.ports;
      const exited = new Promise((resolve) => server.once('exit', resolve));
      serverDownOnPurpose = true;
      server.kill('SIGTERM');
      await withTimeout(10000, 'seabed serve did not stop on SIGTERM', exited);
      const exitCode = server.exitCode;
      const badge = page.locator('#connection');
      await until(5000, 'the #connection badge did not leave "connected" with the server gone',
        async () => !(await badge.getAttribute('class')).split(' ').includes('connected'));
      const shownWhileDown = await badge.textContent();
      server = await startServer('assets/scenarios/pick.json', { ports, append: true });
      await until(15000, 'the #connection badge did not return to "connected"',
        async () => (await badge.getAttribute('class')).split(' ').includes('connected'));
      serverDownOnPurpose = false;
      await until(5000, 'no hello for the restarted server\'s scenario (pick)',
        () => page.evaluate(() => window.seabedViewer.hello.scenario.name === 'pick'));
      const t = await until(5000, 'no state frames from the restarted server',
        () => page.evaluate(() => {
          const st = window.seabedViewer.state;
          return st.t < 5 ? { t: st.t } : null;
        }));
      return `server stopped (exit ${exitCode}); "${shownWhileDown}" while down, then connected again (t = ${t.t.toFixed(2)} s)`;
    });

    if (consoleErrors.length) {
      results.push({ name: 'no console errors', ok: false });
      console.log(`FAIL - console errors on the pages:\n  ${consoleErrors.join('\n  ')}`);
    } else {
      results.push({ name: 'no console errors', ok: true });
      console.log('ok - no console errors');
    }
  } finally {
    await browser.close();
    stopServers();
  }
  const failed = results.filter((r) => !r.ok).length;
  if (failed) console.log(`server log (last lines):\n  ${serverLog.join('\n  ')}`);
  console.log(`viewer: ${results.length - failed} passed, ${failed} failed (${((Date.now() - t0) / 1000).toFixed(1)} s)`);
  return failed ? 1 : 0;
}

const overall = setTimeout(() => {
  console.log(`FAIL: the browser test did not finish within ${kTotalTimeout_ms / 1000} s`);
  stopServers();
  process.exit(1);
}, kTotalTimeout_ms);

main().then((code) => {
  clearTimeout(overall);
  process.exit(code);
}, (e) => {
  clearTimeout(overall);
  console.log(`FAIL: ${e.stack || e.message}`);
  if (serverLog.length) console.log(`server log (last lines):\n  ${serverLog.join('\n  ')}`);
  stopServers();
  process.exit(1);
});
