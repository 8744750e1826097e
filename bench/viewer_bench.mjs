// The viewer's frame rate and page weight, measured in Debian's headless
// Chromium (software GL: SwiftShader) against the real `seabed serve`.
// A benchmark, not a test: it prints figures and asserts nothing.
//
// node bench/viewer_bench.mjs --seabed build/app/seabed [--source-root .]
//      [--scenario assets/scenarios/table_contact.json] [--width 1600 --height 1000]
//      [--seconds 10] [--repeats 3] [--warmup 3] [--json]
//
// - frame rate: requestAnimationFrame callbacks per second of wall time, counted
//   in the page over --seconds, after the arm is drawn and --warmup seconds of
//   the live stream (the run loops, so the arm keeps moving), and the frames
//   the 3D view drew per second (it draws on changes; an older viewer drew at
//   every animation frame, so there both are the same); the median of
//   --repeats windows;
// - page weight: every response the page loads until the arm is drawn: count,
//   bytes on the wire (headers + encoded body) and decoded body bytes, by kind.

import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import net from 'node:net';
import path from 'node:path';

function argument(name, fallback) {
  const i = process.argv.indexOf(`--${name}`);
  if (i >= 0 && i + 1 < process.argv.length) return process.argv[i + 1];
  if (fallback !== undefined) return fallback;
  console.error(`viewer_bench: missing --${name}`);
  process.exit(2);
}

const sourceRoot = path.resolve(argument('source-root', '.'));
const seabed = path.resolve(argument('seabed', path.join(sourceRoot, 'build/app/seabed')));
const scenario = argument('scenario', 'assets/scenarios/table_contact.json');
const width = Number(argument('width', '1600'));
const height = Number(argument('height', '1000'));
const seconds = Number(argument('seconds', '10'));
const repeats = Number(argument('repeats', '3'));
const warmup = Number(argument('warmup', '3'));
const asJson = process.argv.includes('--json');
const chromiumPath = process.env.SEABED_CHROMIUM || '/usr/bin/chromium';
const { chromium } = createRequire(path.join(sourceRoot, 'web', 'package.json'))('playwright-core');

function freePort() {
  return new Promise((resolve) => {
    const s = net.createServer();
    s.listen(0, '127.0.0.1', () => {
      const p = s.address().port;
      s.close(() => resolve(p));
    });
  });
}

async function main() {
  const port = await freePort();
  const wsPort = await freePort();
  const server = spawn(seabed, ['serve', scenario, '--port', String(port), '--ws-port', String(wsPort), '--loop'],
    { cwd: sourceRoot, stdio: ['ignore', 'ignore', 'inherit'] });
  const base = `http://127.0.0.1:${port}`;
  try {
    for (let i = 0; ; ++i) {
      try {
        if ((await fetch(`${base}/healthz`)).ok) break;
      } catch (e) {
        if (i > 150) throw new Error(`seabed serve did not answer on ${base}`);
      }
      await new Promise((r) => setTimeout(r, 100));
    }
    const userDataDir = `/tmp/seabed-viewer-bench-${process.pid}`;
    const context = await chromium.launchPersistentContext(userDataDir, {
      executablePath: chromiumPath,
      headless: true,
      viewport: { width, height },
      args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
        '--disable-component-update', '--disable-sync', '--enable-unsafe-swiftshader'],
    });
    const page = context.pages()[0] || await context.newPage();
    const responses = [];
    page.on('requestfinished', async (request) => {
      const sizes = await request.sizes().catch(() => null);
      const response = await request.response();
      const body = response ? await response.body().catch(() => Buffer.alloc(0)) : Buffer.alloc(0);
      responses.push({
        url: request.url().replace(base, ''),
        wire: sizes ? sizes.responseHeadersSize + sizes.responseBodySize : 0,
        decoded: body.length,
      });
    });
    await page.goto(`${base}/`);
    await page.waitForFunction(() => window.seabedViewer && window.seabedViewer.ready && window.seabedViewer.state &&
      window.seabedViewer.scene.frameCount > 3, null, { timeout: 60000 });
    await page.waitForLoadState('networkidle');
    const loaded = responses.slice();
    await page.waitForTimeout(warmup * 1000);
    const windows = [];
    for (let r = 0; r < repeats; ++r) {
      windows.push(await page.evaluate((ms) => new Promise((resolve) => {
        const scene = window.seabedViewer.scene;
        const f0 = scene.frameCount;
        let frames = 0;
        const t0 = performance.now();
        const tick = (now) => {
          if (now - t0 < ms) {
            frames++;
            requestAnimationFrame(tick);
          } else {
            const s = (now - t0) / 1000;
            resolve({ fps: frames / s, scene_fps: (scene.frameCount - f0) / s });
          }
        };
        requestAnimationFrame(tick);
      }), seconds * 1000));
    }
    await context.close();
    const median = (xs) => xs.slice().sort((a, b) => a - b)[Math.floor(xs.length / 2)];
    const kind = (u) => {
      if (u.startsWith('/vendor/')) return u.split('/').slice(0, 3).join('/');
      if (u.startsWith('/robots/')) return '/robots';
      if (u.startsWith('/viewer/') || u === '/') return '/viewer';
      return '/api';
    };
    const byKind = {};
    for (const r of loaded) {
      const k = kind(r.url);
      byKind[k] = byKind[k] || { requests: 0, wire_bytes: 0, decoded_bytes: 0 };
      byKind[k].requests++;
      byKind[k].wire_bytes += r.wire;
      byKind[k].decoded_bytes += r.decoded;
    }
    const result = {
      viewport: `${width}x${height}`,
      scenario,
      drawn_fps_median: median(windows.map((w) => w.scene_fps)),
      raf_fps_median: median(windows.map((w) => w.fps)),
      fps_windows: windows,
      requests: loaded.length,
      wire_bytes: loaded.reduce((a, r) => a + r.wire, 0),
      decoded_bytes: loaded.reduce((a, r) => a + r.decoded, 0),
      by_kind: byKind,
      urls: loaded.map((r) => r.url),
    };
    if (asJson) {
      console.log(JSON.stringify(result, null, 2));
    } else {
      console.log(`viewport ${result.viewport}, ${scenario}`);
      console.log(`frame rate: median ${result.drawn_fps_median.toFixed(1)} frames drawn per second ` +
        `(${result.raf_fps_median.toFixed(1)} animation frames) over ${repeats} windows of ${seconds} s ` +
        `(${windows.map((w) => `${w.scene_fps.toFixed(1)}/${w.fps.toFixed(1)}`).join(', ')} drawn/animation)`);
      console.log(`page weight: ${result.requests} requests, ${(result.wire_bytes / 1024).toFixed(0)} KiB on the wire, ` +
        `${(result.decoded_bytes / 1024).toFixed(0)} KiB decoded`);
      for (const [k, v] of Object.entries(byKind).sort()) {
        console.log(`  ${k}: ${v.requests} requests, ${(v.wire_bytes / 1024).toFixed(0)} KiB`);
      }
      console.log(`files: ${result.urls.filter((u) => u.includes('/examples/') || u.includes('loader')).join(' ')}`);
    }
  } finally {
    server.kill('SIGTERM');
  }
}

main().catch((e) => {
  console.error(`viewer_bench: ${e.stack || e.message}`);
  process.exit(1);
});
