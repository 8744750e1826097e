// The seabed viewer: connects to `seabed serve` (docs/protocol.md), draws
// the arm and its scene, shows the safety figures, plots the last 10 s,
// offers the controls, and replays recorded runs. docs/viewer.md describes it.

import { Connection, fetchJson, withToken } from './connection.js';
import { Scene3D, kGridSpacing_m, kForceArrow_m_per_N, kMaxArrow_m, kColors } from './scene.js';
import { Plots, threshold } from './plots.js';
import { Controls, plainError, kThreshold, kHysteresis } from './controls.js';
import { PushTool } from './push.js';
import { ReplayBar, parseTimeseries } from './replay.js';
import { SafetyPanel } from './safety.js';

const el = (id) => document.getElementById(id);
const kHelpLive = 'drag a link to push it · drag elsewhere to orbit · right-drag to pan · wheel to zoom to the cursor';
const kNarrow_px = 1100;

const scene = new Scene3D(el('canvas-host'));
const plots = new Plots({ jointError: el('plot-joint-error'), force: el('plot-force'), torque: el('plot-torque') });
const safety = new SafetyPanel({
  panel: el('safety'), figures: el('detection-figures'), alarm: el('alarm'), badge: el('contact-mode'),
});

let hello = null;
let lastState = null;
let messageTimer = null;
let scenarios = null;
let recording = null; // {t0, wall0} while this page's recording runs
let runOverShown = false;

function showMessage(text, isError = true) {
  const m = el('message');
  m.textContent = plainError(text);
  m.classList.toggle('info', !isError);
  m.classList.remove('hidden');
  if (isError) console.warn(`seabed: ${m.textContent}`);
  clearTimeout(messageTimer);
  messageTimer = setTimeout(() => m.classList.add('hidden'), isError ? 10000 : 4000);
}

function showConnection(state, detail) {
  const c = el('connection');
  c.className = `badge ${state}`;
  c.textContent = state === 'connected' ? 'connected' : state === 'reconnecting' ? 'reconnecting…' : 'connecting…';
  c.title = plainError(detail || 'connection to seabed serve');
}

// --- the legend of the 3D view ---

function hex(c) {
  return `#${c.toString(16).padStart(6, '0')}`;
}

function buildLegend() {
  const rows = [
    ['sw', kColors.staticObject, 'table, fixed objects'],
    ['sw', kColors.dynamicObject, 'movable objects'],
    ['sw', kColors.phantom, 'body-region phantom (red: over its limit)'],
    ['sw', 0xc77a10, 'arm tinted amber: contact mode'],
    ['sw', kColors.compareArm, 'compare arm (translucent)'],
    ['sw', kColors.path, 'planned tool path · green ball: target'],
    ['sw', kColors.tool, 'yellow ball: the tool'],
    ['arrow', kColors.contactArrow, 'true contact force'],
    ['arrow', kColors.estimateArrow, 'estimated force F̂ext'],
    ['arrow', kColors.pushArrow, 'your push'],
  ];
  const legend = el('legend3d').querySelector('.rows');
  legend.textContent = '';
  for (const [kind, color, text] of rows) {
    const row = document.createElement('div');
    row.className = 'row';
    const mark = document.createElement('span');
    mark.className = kind;
    if (kind === 'sw') mark.style.background = hex(color);
    else {
      mark.style.color = hex(color);
      mark.textContent = '⟶';
    }
    row.append(mark, text);
    legend.append(row);
  }
  const scale = document.createElement('div');
  scale.className = 'row';
  scale.textContent = `arrows ${kForceArrow_m_per_N * 100} cm per N (at most ${kMaxArrow_m * 100} cm) · grid ${kGridSpacing_m * 100} cm`;
  legend.append(scale);
}
buildLegend();
// Small views keep the legend folded (its summary line stays).
if (window.innerHeight < 800 || window.innerWidth < kNarrow_px) el('legend3d').open = false;

// --- the run: time, pause, run over, recording ---

function duration() {
  return hello && hello.scenario && Number.isFinite(hello.scenario.duration_s) ? hello.scenario.duration_s : null;
}

function isRunOver(frame) {
  if (frame.run_over !== undefined) return !!frame.run_over;
  const d = duration();
  return d != null && frame.t >= d - 1e-9;
}

// Sets a text only when it changed: each change costs the page a layout.
function setText(e, text) {
  if (e.textContent !== text) e.textContent = text;
}

function showRun(frame, replaying) {
  const d = duration();
  setText(el('sim-time'), `t = ${frame.t.toFixed(2)}${d != null ? ` / ${d.toFixed(2)}` : ''} s`);
  setText(el('rtf'), frame.real_time_factor != null
    ? `real time × ${frame.real_time_factor.toFixed(2)} (scale ${frame.time_scale}×)` : '');
  const over = !replaying && isRunOver(frame);
  const state = replaying ? 'replay' : frame.diverged ? 'diverged' : frame.paused ? 'paused' : over ? 'over' : 'running';
  const badge = el('run-state');
  const text = { replay: 'REPLAY', diverged: 'DIVERGED', paused: 'PAUSED', over: 'RUN OVER', running: 'running' }[state];
  if (badge.textContent !== text) {
    badge.textContent = text;
    badge.className = `badge ${state === 'replay' ? 'running' : state}`;
    badge.dataset.state = state;
  }
  const pauseButton = el('pause-toggle');
  setText(pauseButton, frame.paused ? '▶ resume' : '❚❚ pause');
  const flag = (e, cls, on) => {
    if (e.classList.contains(cls) !== on) e.classList.toggle(cls, on);
  };
  flag(pauseButton, 'prominent', !!frame.paused && !over);
  if (pauseButton.disabled !== replaying) pauseButton.disabled = replaying;
  flag(el('run-again'), 'prominent', over || !!frame.diverged);
  if (el('run-again').disabled !== replaying) el('run-again').disabled = replaying;
  controls.setPaused(!!frame.paused);
  // The lasting "run over" state, with the way to start again.
  const showOver = (over || !!frame.diverged) && !replaying;
  if (showOver !== runOverShown) {
    runOverShown = showOver;
    el('run-over').classList.toggle('hidden', !showOver);
  }
  if (showOver) {
    setText(el('run-over-text'), frame.diverged
      ? `the simulation diverged at t = ${frame.t.toFixed(3)} s`
      : `run over at ${d != null ? d.toFixed(2) : frame.t.toFixed(2)} s: the arm holds its last pose`);
  }
  flag(el('compare-badge'), 'hidden', !frame.compare);
  if (frame.compare && frame.compare.controller) {
    setText(el('compare-badge'), `compare: ${frame.compare.controller} (translucent, dashed)`);
  }
  showRecording(frame);
}

function showRecording(frame) {
  // The stream says whether a recording runs (any page may have started it).
  const r = frame.recording !== undefined ? frame.recording : recording;
  const badge = el('rec-badge');
  if (badge.classList.contains('hidden') === !!r) badge.classList.toggle('hidden', !r);
  if (r) {
    const s = Math.max(0, Number.isFinite(r.recorded_s) ? r.recorded_s : frame.t - r.t0);
    setText(badge, `● REC ${Math.floor(s / 60)}:${(s % 60).toFixed(1).padStart(4, '0')}`);
  }
  controls.setRecording(!!r);
}

function showFrame(frame, replaying = false) {
  safety.annotate(frame);
  scene.update(frame);
  safety.update(frame);
  showRun(frame, replaying);
}

// The 3D view takes every live frame (cheap: it draws at its next animation
// frame); the page's text shows the newest once per animation frame: when
// the page falls behind the stream, older frames are skipped there (the
// plots and the run's figures still take every one; the alarm holds on the
// stream's own record of the periods over a limit).
let pendingFrame = null;
function showLatest() {
  const f = pendingFrame;
  pendingFrame = null;
  if (!f || replay.active) return;
  safety.update(f);
  showRun(f, false);
}

const connection = new Connection({
  status: showConnection,
  info: onInfo,
  message: onMessage,
});

function togglePause() {
  const paused = lastState && lastState.paused;
  connection.command(paused ? 'resume' : 'pause').catch((e) => showMessage(plainError(e.message, paused ? 'resume' : 'pause')));
}

function runAgain() {
  connection.command('reset').catch((e) => showMessage(plainError(e.message, 'run again')));
}

// A file name for downloads: the scenario and the local time.
function downloadName(ext) {
  const d = new Date();
  const p = (n) => String(n).padStart(2, '0');
  const stamp = `${d.getFullYear()}-${p(d.getMonth() + 1)}-${p(d.getDate())}_${p(d.getHours())}-${p(d.getMinutes())}-${p(d.getSeconds())}`;
  const name = (hello && hello.scenario && hello.scenario.name) || 'seabed';
  return `${name.replace(/[^\w.-]+/g, '_')}_${stamp}.${ext}`;
}

const controls = new Controls(el('gui-host'), {
  set: (path, value) => connection.set(path, value),
  setMany: (changes) => fetchJson('/api/params', {
    method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(changes),
  }).catch((e) => {
    throw new Error(e.message.replace(/^\/api\/params: HTTP \d+: /, ''));
  }),
  command: (name, args) => connection.command(name, args),
  message: showMessage,
  recording: (on) => {
    recording = on ? { t0: lastState ? lastState.t : 0 } : null;
    if (lastState) showRecording(lastState);
    showMessage(on ? 'recording: "stop recording", then "download"' : 'recording stopped: "download" saves it', false);
  },
  download: () => {
    const a = document.createElement('a');
    a.href = withToken('/api/recording.csv');
    a.download = downloadName('csv');
    document.body.appendChild(a);
    a.click();
    a.remove();
  },
  onView: (key, value) => {
    if (key === 'pushGain') push.gain_N_per_m = value;
    if (key === 'torqueJoint') {
      plots.configure({ torqueJoint: value });
      el('torque-title').textContent = `Torques of ${(hello && hello.joints && hello.joints[value]) || `joint ${value + 1}`} (Nm)`;
      if (replay.active) replay.show(replay.k);
    }
    if (key === 'follow') thresholdRow.follow.checked = value;
  },
});

const push = new PushTool(scene, (msg) => connection.send(msg), el('push-label'));

const replay = new ReplayBar(
  { slider: el('replay-slider'), play: el('replay-play'), time: el('replay-time'), exit: el('replay-exit') },
  (frames, k) => {
    plots.showWindow(frames, k);
    const f = withRecordedLimits(frames[k]);
    safety.reset();
    safety.track(f);
    showFrame(f, true);
  },
  () => {
    push.enabled = true;
    plots.clear();
    safety.setMetrics(null);
    safety.reset();
    el('help').textContent = kHelpLive;
  });

// A replayed frame's phantoms with what the run's metrics.json says about
// them (region, kind, limits); without a force column, metrics.json's list.
function withRecordedLimits(frame) {
  const recorded = safety.metrics && Array.isArray(safety.metrics.safety) ? safety.metrics.safety : [];
  if (!recorded.length) return frame;
  const base = frame.phantoms || recorded.map((r) => ({ name: r.name }));
  const phantoms = base.map((ph) => {
    const r = recorded.find((x) => x.name === ph.name) || {};
    const out = {
      ...ph, region: r.body_region, kind: r.kind, limit_N: r.limit_N,
      quasi_static_limit_N: r.quasi_static_limit_N, transient_limit_N: r.transient_limit_N,
    };
    if (Number.isFinite(ph.force_N) && Number.isFinite(r.limit_N)) out.over_limit = ph.force_N > r.limit_N;
    return out;
  });
  return { ...frame, phantoms };
}

// --- the threshold row above the force plot ---

// A logarithmic slider from 0.5 to 200 N: fine steps where thresholds are small.
const kSliderMin_N = 0.5;
const kSliderMax_N = 200;
const kSliderSteps = 1000;
const toSlider = (v) => Math.round(kSliderSteps * Math.log(v / kSliderMin_N) / Math.log(kSliderMax_N / kSliderMin_N));
const fromSlider = (x) => {
  const v = kSliderMin_N * (kSliderMax_N / kSliderMin_N) ** (x / kSliderSteps);
  return v < 10 ? Math.round(v * 10) / 10 : Math.round(v * 2) / 2;
};

const thresholdRow = (() => {
  const host = el('threshold-row');
  const label = document.createElement('label');
  label.textContent = 'threshold ';
  label.title = 'the contact threshold: contact mode starts when ‖F̂ext‖ passes it';
  const slider = document.createElement('input');
  slider.type = 'range';
  slider.min = '0';
  slider.max = String(kSliderSteps);
  slider.id = 'threshold-slider';
  slider.title = 'contact threshold (logarithmic: 0.5 to 200 N); sent when you let go';
  // The value as a number box: type an exact threshold, Enter sends it.
  const value = document.createElement('input');
  value.type = 'number';
  value.className = 'value';
  value.id = 'threshold-value';
  value.min = '0.1';
  value.step = '0.1';
  value.title = 'the threshold in N: type a value and press Enter';
  label.append(slider, ' ', value, ' N');
  const release = document.createElement('span');
  release.id = 'release-value';
  const followLabel = document.createElement('label');
  followLabel.title = 'changing the threshold also scales the hysteresis, so the release level keeps its share';
  const follow = document.createElement('input');
  follow.type = 'checkbox';
  follow.checked = true;
  follow.id = 'threshold-follow';
  followLabel.append(follow, ' hyst. follows');
  release.title = 'contact mode ends when ‖F̂ext‖ falls below the release level (threshold − hysteresis)';
  host.append(label, release, followLabel);
  slider.addEventListener('input', () => { value.value = fromSlider(Number(slider.value)).toFixed(1); });
  value.addEventListener('change', () => {
    const v = Number(value.value);
    if (!(v > 0)) {
      showMessage(`threshold: expected a force above 0 N, got "${value.value}"`);
      row.show();
      return;
    }
    controls.setThreshold(v).catch(() => {}).finally(() => row.show());
  });
  slider.addEventListener('change', () => {
    controls.setThreshold(fromSlider(Number(slider.value))).catch(() => {}).finally(() => row.show());
  });
  follow.addEventListener('change', () => {
    controls.buttons.follow = follow.checked;
    controls.controllers.follow.updateDisplay();
  });
  const row = {
    slider, follow,
    show() {
      const t = controls.confirmed(kThreshold);
      const h = controls.confirmed(kHysteresis);
      host.classList.toggle('hidden', !Number.isFinite(t));
      if (!Number.isFinite(t)) return;
      if (document.activeElement !== slider) slider.value = String(toSlider(Math.max(kSliderMin_N, t)));
      if (document.activeElement !== value) value.value = String(Math.round(t * 100) / 100);
      release.textContent = Number.isFinite(h) ? `release ${(t - h).toFixed(2)} N` : '';
      release.title = Number.isFinite(h)
        ? `contact mode ends below ${(t - h).toFixed(2)} N: the threshold ${t.toFixed(2)} N minus the hysteresis ${h.toFixed(2)} N` : '';
    },
  };
  return row;
})();

// --- layout: the panel, the splitter, folding and enlarging plots ---

function setPanel(open) {
  document.body.classList.toggle('panel-closed', !open);
  el('panel-toggle').setAttribute('aria-expanded', String(open));
}
setPanel(window.innerWidth >= kNarrow_px);
el('panel-toggle').addEventListener('click', () => setPanel(document.body.classList.contains('panel-closed')));

(() => {
  const splitter = el('splitter');
  let drag = null;
  splitter.addEventListener('pointerdown', (e) => {
    drag = { x: e.clientX, width: el('side').getBoundingClientRect().width };
    splitter.setPointerCapture(e.pointerId);
    splitter.classList.add('dragging');
  });
  splitter.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const main = document.querySelector('main').getBoundingClientRect().width;
    const width = Math.max(260, Math.min(main - 240, drag.width + drag.x - e.clientX));
    document.documentElement.style.setProperty('--side-w', `${width}px`);
  });
  const end = () => {
    drag = null;
    splitter.classList.remove('dragging');
  };
  splitter.addEventListener('pointerup', end);
  splitter.addEventListener('pointercancel', end);
})();

for (const box of document.querySelectorAll('.plot-box')) {
  box.querySelector('.fold').addEventListener('click', () => {
    box.classList.remove('enlarged');
    box.classList.toggle('folded');
    plots.dirty = true;
  });
  box.querySelector('.enlarge').addEventListener('click', () => {
    const on = !box.classList.contains('enlarged');
    document.querySelectorAll('.plot-box.enlarged').forEach((b) => b.classList.remove('enlarged'));
    box.classList.remove('folded');
    box.classList.toggle('enlarged', on);
    box.querySelector('.enlarge').textContent = on ? '✕' : '⤢';
    box.querySelector('.enlarge').title = on ? 'back to the column (Esc)' : 'enlarge this plot';
    plots.dirty = true;
  });
}
// Short windows: the torques (and below 700 px the joint errors too) start
// folded, so the force plot keeps its room; a click on ▸ unfolds them.
if (window.innerHeight < 800) el('box-torque').classList.add('folded');
if (window.innerHeight < 700) el('box-joint-error').classList.add('folded');

el('force-scale').addEventListener('change', (e) => {
  plots.configure({ forceScale: e.target.value });
  if (replay.active) replay.show(replay.k);
});

document.addEventListener('keydown', (e) => {
  if (e.key === 'Escape') {
    document.querySelectorAll('.plot-box.enlarged').forEach((b) => {
      b.classList.remove('enlarged');
      b.querySelector('.enlarge').textContent = '⤢';
    });
    plots.dirty = true;
  }
  const typing = e.target && /^(INPUT|SELECT|TEXTAREA|BUTTON)$/.test(e.target.tagName);
  if (e.key === ' ' && !typing && hello && hello.mode !== 'replay') {
    e.preventDefault();
    togglePause();
  }
});

el('pause-toggle').addEventListener('click', togglePause);
el('run-again').addEventListener('click', runAgain);
el('run-over-again').addEventListener('click', runAgain);
el('camera-reset').addEventListener('click', () => scene.resetCamera());
el('camera-focus').addEventListener('click', () => {
  if (!scene.focusTool()) showMessage('no tool position yet', false);
});

// --- messages from the server ---

function showDescription() {
  const file = hello && hello.scenario ? hello.scenario.file : null;
  const listed = scenarios && scenarios.find((s) => s.file === file);
  const text = (hello && hello.scenario && hello.scenario.description) || (listed && listed.description) || '';
  const name = hello && hello.scenario ? hello.scenario.name : '';
  el('scenario-description').textContent = text ? `${name}: ${text}` : '';
}

function onInfo(info) {
  el('scenario-name').textContent = info.scenario ? `${info.scenario.name} (${info.scenario.controller})` : '';
  scene.loadRobot(info.robot_url).catch((e) => showMessage(e.message));
  if (!scenarios && info.mode !== 'replay') {
    fetchJson('/api/scenarios').then((r) => {
      scenarios = r.scenarios;
      controls.setScenarios(r.scenarios, hello && hello.scenario ? hello.scenario.file : info.scenario.file);
      showDescription();
    }).catch((e) => showMessage(`the scenario list: ${e.message}`));
  }
}

async function fetchReplayMetrics(url) {
  try {
    const m = await fetchJson(url);
    safety.setMetrics(m);
    if (replay.active) replay.show(replay.k);
  } catch (e) {
    safety.setMetrics(null);
    showMessage(`the run's metrics.json: ${e.message}`);
  }
}

async function startServerReplay() {
  try {
    const url = (hello.replay && hello.replay.timeseries_url) || '/api/replay/timeseries.csv';
    const response = await fetch(withToken(url));
    if (!response.ok) throw new Error(`HTTP ${response.status}`);
    const { frames } = parseTimeseries(await response.text(), 'the recorded timeseries.csv', replayLevels());
    replay.load(frames, hello.scenario ? hello.scenario.name : 'recording', false);
  } catch (e) {
    showMessage(`the recording to replay: ${e.message}`);
  }
  fetchReplayMetrics((hello.replay && hello.replay.metrics_url) || '/api/replay/metrics.json');
}

// The contact levels for a replay whose file has none: the server's replay
// scene when it has them (hello.replay: from the scenario file metrics.json
// names), else the live parameters of this page.
function replayLevels() {
  const r = (hello && hello.replay) || {};
  if (Number.isFinite(r.threshold_N)) {
    return { threshold_N: r.threshold_N, release_N: Number.isFinite(r.release_N) ? r.release_N : null };
  }
  const p = (hello && hello.params) || {};
  const t = p[kThreshold];
  const h = p[kHysteresis];
  return Number.isFinite(t) ? { threshold_N: t, release_N: Number.isFinite(h) ? t - h : null } : null;
}

function onHello(msg) {
  const firstJoints = !hello || (hello.joints || []).join() !== (msg.joints || []).join();
  hello = msg;
  scene.loadRobot(msg.robot_url).catch((e) => showMessage(e.message));
  scene.setHello(msg);
  safety.reset();
  plots.configure({ joints: msg.joints || [], compare: !!msg.compare });
  plots.clear();
  if (firstJoints) controls.setJoints(msg.joints || [], plots.torqueJoint);
  el('torque-title').textContent = `Torques of ${(msg.joints || [])[plots.torqueJoint] || `joint ${plots.torqueJoint + 1}`} (Nm)`;
  controls.setParams(msg.params || {});
  thresholdRow.show();
  if (msg.scenario) {
    controls.setCurrentScenario(msg.scenario.file);
    el('scenario-name').textContent = `${msg.scenario.name} (${msg.scenario.controller})`;
  }
  showDescription();
  controls.setCompare(!!msg.compare);
  const replaying = msg.mode === 'replay';
  controls.setSimulationEnabled(!replaying);
  push.enabled = !replaying;
  const sceneNote = !replaying || !msg.replay ? ''
    : msg.replay.scene_file ? ` · scene and contact levels from ${msg.replay.scene_file} as it is now`
      : ` · ${msg.replay.scene_missing || 'no scene objects'}`;
  const robotNote = replaying && msg.replay && msg.replay.robot_missing ? ` · ${msg.replay.robot_missing}` : '';
  el('help').textContent = replaying
    ? `replaying a recorded run: move the time slider below · drag to orbit · wheel to zoom${sceneNote}${robotNote}`
    : kHelpLive;
  if (replaying) startServerReplay();
}

function onMessage(msg) {
  switch (msg.type) {
    case 'hello':
      onHello(msg);
      break;
    case 'state': {
      lastState = msg;
      const compare = !!msg.compare;
      if (compare !== plots.compare) {
        plots.configure({ compare });
        controls.setCompare(compare);
      }
      if (hello && hello.scenario) msg.controller = hello.scenario.controller;
      if (!replay.active) {
        plots.push(msg);
        safety.track(msg);
        safety.annotate(msg);
        scene.update(msg);
        if (!pendingFrame) requestAnimationFrame(showLatest);
        pendingFrame = msg;
      }
      break;
    }
    case 'params':
      controls.setParams(msg.params || {});
      thresholdRow.show();
      break;
    case 'event':
      // run_over: the lasting "run over" state shows it (showRun).
      if (msg.name === 'diverged') showMessage(`the simulation diverged at t = ${msg.t.toFixed(3)} s`);
      else if (msg.name === 'scenario_loaded') showMessage('scenario loaded', false);
      else if (msg.name === 'reset') recording = null;
      else if (msg.name === 'recording_full') {
        recording = null;
        showMessage('the recording is full and stopped (300 s): download it', false);
      }
      break;
    case 'error':
      // Errors of requests with a caller were shown by it; the rest (pushes,
      // messages the server could not read) here.
      if (!msg.answered) showMessage(plainError(msg.message, 'server'));
      break;
    default:
      break;
  }
}

el('replay-file').addEventListener('change', async (e) => {
  const file = e.target.files[0];
  if (!file) return;
  try {
    const { frames } = parseTimeseries(await file.text(), file.name, null);
    push.enabled = false;
    safety.setMetrics(null);
    replay.load(frames, file.name, !(hello && hello.mode === 'replay'));
    el('help').textContent = `replaying ${file.name}: move the time slider below · "back to live" returns`;
  } catch (err) {
    showMessage(err.message);
  }
  e.target.value = '';
});

el('replay-metrics').addEventListener('change', async (e) => {
  const file = e.target.files[0];
  if (!file) return;
  try {
    const m = JSON.parse(await file.text());
    if (!m || typeof m !== 'object' || !('verdict' in m)) throw new Error('not a metrics.json of seabed run (no verdict)');
    safety.setMetrics(m);
    if (replay.active) replay.show(replay.k);
  } catch (err) {
    showMessage(`${file.name}: ${err.message}`);
  }
  e.target.value = '';
});

// For the browser tests and the curious: the viewer's state on the console.
window.seabedViewer = {
  scene,
  plots,
  safety,
  controls,
  connection,
  replay,
  push,
  thresholdRow,
  get hello() { return hello; },
  get state() { return lastState; },
  get ready() { return scene.ready; },
  linkScreenPoint: (name) => scene.linkScreenPoint(name),
  threshold,
};

connection.start();
