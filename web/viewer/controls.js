// The control panel (lil-gui). Each parameter control shows the value the
// server acknowledged: a change is sent as a `set`, shown as the ack's value,
// reverted (with the server's error text) on `error`, and follows the
// `params` broadcasts of changes made by other clients.

import GUI from 'lil-gui';

export const kThreshold = 'control.contact_threshold_N';
export const kHysteresis = 'control.contact_hysteresis_N';

// Known parameters (docs/protocol.md): folder, label with unit, slider range.
const kParams = {
  'control.contact_threshold_N': { folder: 'Contact supervisor', label: 'threshold (N)', min: 0.5, max: 50, step: 0.1 },
  'control.contact_hysteresis_N': { folder: 'Contact supervisor', label: 'hysteresis (N)', min: 0, max: 20, step: 0.1 },
  'control.contact_min_dwell_s': { folder: 'Contact supervisor', label: 'min dwell (s)', min: 0, max: 2, step: 0.01 },
  'control.contact_release_distance_m': { folder: 'Contact supervisor', label: 'release distance (m)', min: 0, max: 0.1, step: 0.001 },
  'control.contact_release_blend_s': { folder: 'Contact supervisor', label: 'release blend (s)', min: 0, max: 2, step: 0.01 },
  'control.contact_mode': { folder: 'Contact supervisor', label: 'supervisor on' },
  'control.contact_hold_friction': { folder: 'Contact supervisor', label: 'hold friction comp.' },
  'control.detector.kind': { folder: 'Contact supervisor', label: 'detector', options: ['cartesian', 'joint', 'highpass', 'adaptive'] },
  'control.detector.highpass_time_constant_s': { folder: 'Contact supervisor', label: 'high-pass T (s)', min: 0.01, max: 5, step: 0.01 },
  'control.detector.adaptive_speed_gain_Ns_per_m': { folder: 'Contact supervisor', label: 'speed gain (N s/m)', min: 0, max: 100, step: 1 },
  'control.detector.joint_contact_threshold_Nm': { folder: 'Contact supervisor', label: 'joint contact level (Nm)', step: 0.1 },
  'control.detector.joint_collision_threshold_Nm': { folder: 'Contact supervisor', label: 'joint collision level (Nm)', step: 0.1 },
  'control.detector.joint_fallback': { folder: 'Contact supervisor', label: 'joint fallback' },
  'control.reaction.kind': { folder: 'Contact supervisor', label: 'reaction', options: ['hold', 'stop', 'retreat'] },
  'control.reaction.retreat_distance_m': { folder: 'Contact supervisor', label: 'retreat distance (m)', min: 0.005, max: 0.3, step: 0.005 },
  'control.reaction.retreat_time_s': { folder: 'Contact supervisor', label: 'retreat time (s)', min: 0.01, max: 2, step: 0.01 },
  'control.reaction.hold_give_way_m': { folder: 'Contact supervisor', label: 'hold gives way at (m)', min: 0.001, max: 0.1, step: 0.001 },
  'control.controller': { folder: 'Scenario', label: 'controller', options: ['basic', 'extended'] },
  'control.friction_compensation': { folder: 'Scenario', label: 'friction comp.', options: ['paper', 'breakaway'] },
  'control.bumpless_start': { folder: 'Scenario', label: 'bumpless start' },
  'control.gains.k_theta_Nm_per_rad': { folder: 'Gains', label: 'k_θ (Nm/rad)', step: 1 },
  'control.gains.d_theta_Nms_per_rad': { folder: 'Gains', label: 'd_θ (Nms/rad)', step: 0.1 },
  'control.gains.k_q_Nm_per_rad': { folder: 'Gains', label: 'k_q (Nm/rad)', step: 1 },
  'control.gains.d_q_Nms_per_rad': { folder: 'Gains', label: 'd_q (Nms/rad)', step: 0.1 },
  'control.gains.k_i_Nm_per_rad_s': { folder: 'Gains', label: 'k_i (Nm/(rad s))', step: 1 },
  'control.gains.integral_zone_m': { folder: 'Gains', label: 'integral zone (m)', min: 0, max: 0.1, step: 0.001 },
  'server.time_scale': { folder: 'Simulation', label: 'time scale (×)', min: 0.1, max: 10, step: 0.1 },
  'server.stream_hz': { folder: 'Simulation', label: 'stream rate (Hz)', min: 1, max: 240, step: 1 },
  'model_errors.motor_offset_deg': { folder: 'Model errors', label: 'motor offset (deg)', min: -10, max: 10, step: 0.1 },
  'model_errors.gravity_scale': { folder: 'Model errors', label: 'gravity ×', min: 0.5, max: 1.5, step: 0.01 },
  'model_errors.stiffness_scale': { folder: 'Model errors', label: 'stiffness ×', min: 0.5, max: 1.5, step: 0.01 },
  'model_errors.transmission_scale': { folder: 'Model errors', label: 'transmission ×', min: 0.5, max: 1.5, step: 0.01 },
  'model_errors.friction_scale': { folder: 'Model errors', label: 'friction ×', min: 0, max: 3, step: 0.01 },
};
const kFolderOrder = ['Simulation', 'Scenario', 'Contact supervisor', 'Gains', 'Model errors', 'Recording', 'View', 'Other'];

function same(a, b) {
  return JSON.stringify(a) === JSON.stringify(b);
}

// A label for a parameter path, for messages in plain words.
export function paramLabel(path) {
  const meta = kParams[path];
  return meta ? `${meta.label.replace(/ \(.*\)$/, '')}` : path;
}

// An error text for people: known parameter paths and JSON pointers as
// their labels, the name before the message not repeated, and anything
// that looks like a file system path cut to its file name (the server sends
// none; this keeps one from showing if it ever does).
export function plainError(text, prefix = '') {
  let t = String(text || '');
  t = t.replace(/(?:[A-Za-z]:)?(?:\.{0,2}\/|\/)?(?:[\w.~-]+\/)+([\w.-]+\.[A-Za-z0-9]{1,6})\b/g, '$1');
  t = t.replace(/\.\.\.\/|…\//g, '');
  // How the server names the source of an override means nothing in a browser.
  t = t.replace(/ \(set by --set [^)]*\)/g, '');
  for (const path of Object.keys(kParams)) {
    const pointer = `/${path.replace(/\./g, '/')}`;
    t = t.split(pointer).join(paramLabel(path)).split(path).join(paramLabel(path));
  }
  t = t.replace(/\bcontact_threshold_N\b/g, 'threshold').replace(/\bcontact_hysteresis_N\b/g, 'hysteresis');
  // "file.json: field: why" reads better as "field: why (file.json)".
  const file = /^([\w.-]+\.(?:json|csv|urdf|obj)): (.+)$/s.exec(t);
  if (file) t = `${file[2]} (${file[1]})`;
  if (prefix && !t.startsWith(`${prefix}:`) && !t.startsWith(`${prefix} `)) t = `${prefix}: ${t}`;
  return t;
}

export class Controls {
  // actions: {set(path, value) -> Promise<ack>, setMany({path: value}) ->
  // Promise<{applied}>, command(name, args) -> Promise<ack>,
  // message(text, isError), recording(on), download(), onView(key, value)}.
  constructor(container, actions) {
    this.actions = actions;
    this.gui = new GUI({ container, title: 'seabed controls' });
    this.folders = {};
    for (const name of kFolderOrder) {
      this.folders[name] = this.gui.addFolder(name);
      if (name === 'Gains' || name === 'Model errors' || name === 'Other') this.folders[name].close();
    }
    this.params = new Map(); // path -> {confirmed, holder, controllers, pending}
    this.commandButtons();
  }

  commandButtons() {
    const sim = this.folders['Simulation'];
    const a = this.actions;
    const fail = (name) => (e) => a.message(plainError(e.message, name), true);
    const run = (name, args) => () => a.command(name, args).catch(fail(name));
    this.paused = false;
    this.buttons = {
      pauseToggle: () => a.command(this.paused ? 'resume' : 'pause').catch(fail(this.paused ? 'resume' : 'pause')),
      step: () => a.command('step', { periods: this.buttons.periods }).catch(fail('step')),
      periods: 10,
      reset: run('reset'),
      record_start: () => a.command('record_start').then(() => a.recording(true)).catch(fail('start recording')),
      record_stop: () => a.command('record_stop').then(() => a.recording(false)).catch(fail('stop recording')),
      download: () => a.download(),
      scenario: '',
      compare: false,
      follow: true,
      release: '–',
      pushGain: 150,
      torqueJoint: 1,
    };
    const b = this.buttons;
    this.controllers = {};
    this.controllers.pauseToggle = sim.add(b, 'pauseToggle').name('❚❚ pause');
    this.controllers.step = sim.add(b, 'step').name('step (while paused)');
    this.controllers.periods = sim.add(b, 'periods', 1, 10000, 1).name('step: control periods');
    this.controllers.reset = sim.add(b, 'reset').name('⟲ run again from t = 0');
    this.controllers.step.disable();

    const scenario = this.folders['Scenario'];
    this.onScenarioPicked = (file) => {
      if (!file || file === this.currentScenario) return;
      a.command('load_scenario', { file }).catch((e) => {
        a.message(plainError(e.message, 'load scenario'), true);
        b.scenario = this.currentScenario;
        this.controllers.scenario.updateDisplay();
      });
    };
    this.controllers.scenario = scenario.add(b, 'scenario', []).name('scenario');
    this.controllers.scenario.domElement.dataset.path = 'scenario';
    this.controllers.scenario.onFinishChange(this.onScenarioPicked);
    this.controllers.compare = scenario.add(b, 'compare').name('compare with the other controller');
    this.controllers.compare.domElement.dataset.path = 'compare';
    this.controllers.compare.onFinishChange((on) => {
      a.command('compare', { on }).catch((e) => {
        a.message(plainError(e.message, 'compare'), true);
        b.compare = !on;
        this.controllers.compare.updateDisplay();
      });
    });

    for (const name of ['step', 'reset']) this.controllers[name].domElement.dataset.path = `command.${name}`;
    this.controllers.pauseToggle.domElement.dataset.path = 'command.pause_toggle';

    const sup = this.folders['Contact supervisor'];
    this.controllers.follow = sup.add(b, 'follow').name('hysteresis follows threshold');
    this.controllers.follow.domElement.dataset.path = 'view.follow';
    this.controllers.follow.domElement.title =
      'changing the threshold also scales the hysteresis, so the release level keeps its share of the threshold';
    this.controllers.follow.onChange((v) => a.onView('follow', v));
    this.controllers.release = sup.add(b, 'release').name('release level (N)').disable();
    this.controllers.release.domElement.dataset.path = 'view.release';
    this.controllers.release.domElement.classList.add('readout');

    const rec = this.folders['Recording'];
    this.controllers.record_start = rec.add(b, 'record_start').name('● start recording');
    this.controllers.record_stop = rec.add(b, 'record_stop').name('■ stop recording');
    this.controllers.download = rec.add(b, 'download').name('download recording (CSV)');
    for (const name of ['record_start', 'record_stop', 'download']) this.controllers[name].domElement.dataset.path = `command.${name}`;

    const view = this.folders['View'];
    view.add(b, 'pushGain', 10, 500, 10).name('push gain (N/m of drag)')
      .onChange((v) => a.onView('pushGain', v));
    this.onTorqueJoint = (v) => a.onView('torqueJoint', v);
    this.controllers.torqueJoint = view.add(b, 'torqueJoint', { 'joint 1': 0 }).name('torque plot')
      .onChange(this.onTorqueJoint);
  }

  // The run's pause state: one toggle, and step only while paused.
  setPaused(paused) {
    if (paused === this.paused) return;
    this.paused = paused;
    this.controllers.pauseToggle.name(paused ? '▶ resume' : '❚❚ pause');
    this.controllers.step.enable(paused && this.simulationEnabled !== false);
  }

  setRecording(on) {
    this.controllers.record_start.enable(!on);
    this.controllers.record_stop.enable(on);
  }

  // The release level (threshold − hysteresis) the server confirmed.
  showRelease() {
    const t = this.value(kThreshold);
    const h = this.value(kHysteresis);
    this.buttons.release = Number.isFinite(t) && Number.isFinite(h) ? `${(t - h).toFixed(2)} N` : '–';
    this.controllers.release.updateDisplay();
  }

  setScenarios(list, current) {
    const options = {};
    for (const s of list) options[`${s.name} (${s.duration_s} s)`] = s.file;
    const old = this.controllers.scenario;
    const replacement = this.folders['Scenario'].add(this.buttons, 'scenario', options).name('scenario');
    replacement.domElement.dataset.path = 'scenario';
    replacement.onFinishChange(this.onScenarioPicked);
    old.destroy();
    // Keep the picker first in its folder.
    replacement.domElement.parentElement.prepend(replacement.domElement);
    this.controllers.scenario = replacement;
    this.scenariosListed = true;
    this.setCurrentScenario(current);
  }

  // Until the list is there the picker has no names: it would show the file
  // itself, so it shows nothing.
  setCurrentScenario(file) {
    this.currentScenario = file;
    if (!this.scenariosListed) return;
    this.buttons.scenario = file;
    this.controllers.scenario.updateDisplay();
  }

  setJoints(joints, torqueJoint) {
    const options = {};
    joints.forEach((name, i) => { options[name] = i; });
    const old = this.controllers.torqueJoint;
    this.buttons.torqueJoint = torqueJoint;
    const c = this.folders['View'].add(this.buttons, 'torqueJoint', options).name('torque plot');
    c.onChange(this.onTorqueJoint);
    old.destroy();
    this.controllers.torqueJoint = c;
  }

  setCompare(on) {
    this.buttons.compare = on;
    this.controllers.compare.updateDisplay();
  }

  // All parameters from a hello or GET /api/params: builds missing controls,
  // shows the values.
  setParams(params) {
    for (const [path, value] of Object.entries(params)) {
      if (!this.params.has(path)) this.addParam(path, value);
      this.confirm(path, value);
    }
  }

  addParam(path, value) {
    const meta = kParams[path] || { folder: 'Other', label: path };
    const folder = this.folders[meta.folder] || this.folders['Other'];
    const entry = { confirmed: value, holder: {}, controllers: [], pending: false, isArray: Array.isArray(value) };
    const keys = entry.isArray ? value.map((_, i) => i) : ['v'];
    const send = () => this.send(path);
    for (const key of keys) {
      const v = entry.isArray ? value[key] : value;
      entry.holder[key] = v;
      const label = entry.isArray ? `${meta.label} [joint ${key + 1}]` : meta.label;
      let c;
      if (meta.options) c = folder.add(entry.holder, key, meta.options);
      else if (typeof v === 'number' && meta.min !== undefined) c = folder.add(entry.holder, key, meta.min, meta.max, meta.step);
      else if (typeof v === 'number') c = folder.add(entry.holder, key).step(meta.step || 0.01);
      else c = folder.add(entry.holder, key);
      c.name(label);
      c.domElement.dataset.path = entry.isArray ? `${path}.${key}` : path;
      c.onFinishChange(send);
      entry.controllers.push(c);
    }
    this.params.set(path, entry);
  }

  value(path) {
    const e = this.params.get(path);
    if (!e) return undefined;
    return e.isArray ? e.controllers.map((_, i) => e.holder[i]) : e.holder.v;
  }

  show(path, value) {
    const e = this.params.get(path);
    if (e.isArray && Array.isArray(value)) value.forEach((v, i) => { e.holder[i] = v; });
    else if (!e.isArray) e.holder.v = value;
    e.controllers.forEach((c) => c.updateDisplay());
  }

  confirm(path, value) {
    const e = this.params.get(path);
    if (!e) return;
    e.confirmed = value;
    if (!e.pending) this.show(path, value);
    if (path === kThreshold || path === kHysteresis) this.showRelease();
  }

  confirmed(path) {
    const e = this.params.get(path);
    return e ? e.confirmed : undefined;
  }

  send(path) {
    const e = this.params.get(path);
    const value = this.value(path);
    if (same(value, e.confirmed)) return;
    if (path === kThreshold) {
      this.setThreshold(value).catch(() => {});
      return;
    }
    e.pending = true;
    e.controllers.forEach((c) => c.domElement.classList.add('pending'));
    const done = () => {
      e.pending = false;
      e.controllers.forEach((c) => c.domElement.classList.remove('pending'));
    };
    this.actions.set(path, value).then((ack) => {
      done();
      this.confirm(path, ack.value !== undefined ? ack.value : value);
      if (ack.reset) this.actions.message(`${path} = ${JSON.stringify(ack.value)}: the scenario restarted`, false);
    }).catch((err) => {
      done();
      this.show(path, e.confirmed);
      this.actions.message(plainError(err.message, paramLabel(path)), true);
    });
  }

  // A new threshold; with "hysteresis follows" the hysteresis keeps its
  // share of the threshold, both sent as one change (validated together, so
  // lowering the threshold below the old hysteresis is no refusal).
  // Resolves with the applied values; rejects (after showing why) when refused.
  setThreshold(threshold_N) {
    const t = this.params.get(kThreshold);
    const h = this.params.get(kHysteresis);
    if (!t) return Promise.reject(new Error('no threshold parameter'));
    const changes = { [kThreshold]: threshold_N };
    if (this.buttons.follow && h && Number.isFinite(h.confirmed) && t.confirmed > 0) {
      const share = h.confirmed / t.confirmed;
      changes[kHysteresis] = Math.round(threshold_N * share * 1000) / 1000;
    }
    const entries = Object.keys(changes).map((p) => this.params.get(p)).filter(Boolean);
    for (const e of entries) {
      e.pending = true;
      e.controllers.forEach((c) => c.domElement.classList.add('pending'));
    }
    this.show(kThreshold, threshold_N);
    const done = () => entries.forEach((e) => {
      e.pending = false;
      e.controllers.forEach((c) => c.domElement.classList.remove('pending'));
    });
    return this.actions.setMany(changes).then((answer) => {
      done();
      for (const [p, v] of Object.entries(answer.applied || changes)) this.confirm(p, v);
      return answer.applied || changes;
    }).catch((err) => {
      done();
      for (const p of Object.keys(changes)) this.show(p, this.params.get(p).confirmed);
      this.showRelease();
      let why = plainError(err.message, 'threshold');
      if (!this.buttons.follow && /hysteresis/.test(why)) {
        why += ' (lower the hysteresis first, or tick "hysteresis follows threshold")';
      }
      this.actions.message(why, true);
      throw err;
    });
  }

  // Replay: the simulation cannot be changed; only the view settings stay.
  setSimulationEnabled(on) {
    this.simulationEnabled = on;
    for (const [name, folder] of Object.entries(this.folders)) {
      if (name !== 'View') folder.controllersRecursive().forEach((c) => c.enable(on));
    }
    this.controllers.release.disable();
    this.controllers.step.enable(on && this.paused);
  }
}
