// The seabed viewer: connects to `seabed serve` (docs/protocol.md), draws
// the arm and its scene, plots the last 10 s, offers the controls, and
// replays recorded runs. docs/viewer.md describes it.

import { Connection, fetchJson, withToken } from './connection.js';
import { Scene3D, kGridSpacing_m, kForceArrow_m_per_N } from './scene.js';
import { Plots } from './plots.js';
import { Controls } from './controls.js';
import { PushTool } from './push.js';
import { ReplayBar, parseTimeseries } from './replay.js';

const el = (id) => document.getElementById(id);
const kHelpLive = 'drag a link to push it · drag elsewhere to orbit · wheel to zoom';

const scene = new Scene3D(el('canvas-host'));
const plots = new Plots({ jointError: el('plot-joint-error'), force: el('plot-force'), torque: el('plot-torque') });
el('scale-label').textContent =
  `grid: ${kGridSpacing_m * 100} cm squares · forces: ${kForceArrow_m_per_N * 100} cm per N ` +
  '(red contact, cyan estimate, yellow push)';

let hello = null;
let lastState = null;
let messageTimer = null;
let scenariosFetched = false;

function showMessage(text, isError = true) {
  const m = el('message');
  m.textContent = text;
  m.classList.toggle('info', !isError);
  m.classList.remove('hidden');
  if (isError) console.warn(`seabed: ${text}`);
  clearTimeout(messageTimer);
  messageTimer = setTimeout(() => m.classList.add('hidden'), isError ? 8000 : 4000);
}

function showConnection(state, detail) {
  const c = el('connection');
  c.className = `badge ${state}`;
  c.textContent = state === 'connected' ? 'connected' : state === 'reconnecting' ? 'reconnecting…' : 'connecting…';
  c.title = detail || 'connection to seabed serve';
}

function showFrame(frame) {
  const badge = el('contact-mode');
  const on = !!frame.contact_mode;
  badge.className = `badge ${on ? 'on' : 'off'}`;
  badge.dataset.state = on ? 'on' : 'off';
  badge.textContent = on ? 'CONTACT MODE' : 'free motion';
  const paused = frame.paused ? ' (paused)' : '';
  el('sim-time').textContent = `t = ${frame.t.toFixed(2)} s${paused}`;
  el('rtf').textContent = frame.real_time_factor != null
    ? `real-time factor ${frame.real_time_factor.toFixed(2)} (time scale ${frame.time_scale}×)` : '';
  el('compare-badge').classList.toggle('hidden', !frame.compare);
  if (frame.compare && frame.compare.controller) {
    el('compare-badge').textContent = `compare: ${frame.compare.controller} (translucent)`;
  }
}

const connection = new Connection({
  status: showConnection,
  info: onInfo,
  message: onMessage,
});

const controls = new Controls(el('gui-host'), {
  set: (path, value) => connection.set(path, value),
  command: (name, args) => connection.command(name, args),
  message: showMessage,
  download: () => {
    const a = document.createElement('a');
    a.href = withToken('/api/recording.csv');
    a.download = 'recording.csv';
    document.body.appendChild(a);
    a.click();
    a.remove();
  },
  onView: (key, value) => {
    if (key === 'pushGain') push.gain_N_per_m = value;
    if (key === 'torqueJoint') {
      plots.configure({ torqueJoint: value });
      if (replay.active) replay.show(replay.k);
    }
  },
});

const push = new PushTool(scene, (msg) => connection.send(msg), el('push-label'));

const replay = new ReplayBar(
  { slider: el('replay-slider'), play: el('replay-play'), time: el('replay-time'), exit: el('replay-exit') },
  (frames, k) => {
    scene.update(frames[k]);
    plots.showWindow(frames, k);
    showFrame(frames[k]);
  },
  () => {
    push.enabled = true;
    plots.clear();
    el('help').textContent = kHelpLive;
  });

function onInfo(info) {
  el('scenario-name').textContent = info.scenario ? `${info.scenario.name} (${info.scenario.controller})` : '';
  scene.loadRobot(info.robot_url).catch((e) => showMessage(e.message));
  if (!scenariosFetched && info.mode !== 'replay') {
    fetchJson('/api/scenarios').then((r) => {
      scenariosFetched = true;
      controls.setScenarios(r.scenarios, hello && hello.scenario ? hello.scenario.file : info.scenario.file);
    }).catch((e) => showMessage(`scenario list: ${e.message}`));
  }
}

async function startServerReplay() {
  try {
    const url = (hello.replay && hello.replay.timeseries_url) || '/api/replay/timeseries.csv';
    const response = await fetch(withToken(url));
    if (!response.ok) throw new Error(`HTTP ${response.status}`);
    const { frames } = parseTimeseries(await response.text(), 'the server\'s timeseries.csv');
    replay.load(frames, hello.scenario ? hello.scenario.name : 'recording', false);
  } catch (e) {
    showMessage(`the recording to replay: ${e.message}`);
  }
}

function onHello(msg) {
  const firstJoints = !hello || (hello.joints || []).join() !== (msg.joints || []).join();
  hello = msg;
  scene.loadRobot(msg.robot_url).catch((e) => showMessage(e.message));
  scene.setHello(msg);
  plots.configure({ joints: msg.joints || [], compare: !!msg.compare });
  plots.clear();
  if (firstJoints) controls.setJoints(msg.joints || [], plots.torqueJoint);
  controls.setParams(msg.params || {});
  if (msg.scenario) {
    controls.setCurrentScenario(msg.scenario.file);
    el('scenario-name').textContent = `${msg.scenario.name} (${msg.scenario.controller})`;
  }
  controls.setCompare(!!msg.compare);
  const replaying = msg.mode === 'replay';
  controls.setSimulationEnabled(!replaying);
  push.enabled = !replaying;
  el('help').textContent = replaying
    ? 'replaying a recorded run: move the time slider below · drag to orbit · wheel to zoom'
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
      if (!replay.active) {
        scene.update(msg);
        plots.push(msg);
        showFrame(msg);
      }
      break;
    }
    case 'params':
      controls.setParams(msg.params || {});
      break;
    case 'event':
      if (msg.name === 'run_over') showMessage(`the scenario is over at t = ${msg.t.toFixed(2)} s (reset to run it again)`, false);
      else if (msg.name === 'diverged') showMessage(`the simulation diverged at t = ${msg.t.toFixed(3)} s`);
      else if (msg.name === 'scenario_loaded') showMessage('scenario loaded', false);
      else if (msg.name === 'recording_full') showMessage('the recording is full and stopped (300 s): download it', false);
      break;
    case 'error':
      // Errors of requests with a caller were shown by it; the rest (pushes,
      // messages the server could not read) here.
      if (!msg.answered) showMessage(`server: ${msg.message}`);
      break;
    default:
      break;
  }
}

el('replay-file').addEventListener('change', async (e) => {
  const file = e.target.files[0];
  if (!file) return;
  try {
    const { frames } = parseTimeseries(await file.text(), file.name);
    push.enabled = false;
    replay.load(frames, file.name, !(hello && hello.mode === 'replay'));
    el('help').textContent = `replaying ${file.name}: move the time slider below · "back to live" returns`;
  } catch (err) {
    showMessage(err.message);
  }
  e.target.value = '';
});

// For the browser tests and the curious: the viewer's state on the console.
window.seabedViewer = {
  scene,
  plots,
  controls,
  connection,
  replay,
  push,
  get hello() { return hello; },
  get state() { return lastState; },
  get ready() { return scene.ready; },
  linkScreenPoint: (name) => scene.linkScreenPoint(name),
};

connection.start();
