// Pushing the arm with the mouse: a press on a link grabs the point under the
// cursor; dragging pulls it with a force of gain × drag (N per metre of
// drag, in the simulation's world frame), at most the protocol's 50 N. The
// force is drawn as an arrow from the grabbed point towards the cursor and
// sent as `push` commands repeated while the button is held (the server drops
// a push after 0.5 s without a repeat); releasing sends `push_end`. Orbiting
// is off while a link is held.

import * as THREE from 'three';

export const kMaxPushForce_N = 50;
const kRepeatInterval_ms = 100;

export class PushTool {
  // scene: Scene3D; send(msg): fire-and-forget to the server; label: element.
  constructor(scene, send, label) {
    this.scene = scene;
    this.send = send;
    this.label = label;
    this.gain_N_per_m = 150;
    this.enabled = true;
    this.drag = null;
    const canvas = scene.canvas;
    // Capture phase: this runs before OrbitControls' own pointerdown handler,
    // which checks `enabled`.
    canvas.addEventListener('pointerdown', (e) => this.down(e), { capture: true });
    canvas.addEventListener('pointermove', (e) => this.move(e));
    canvas.addEventListener('pointerup', (e) => this.up(e));
    canvas.addEventListener('pointercancel', (e) => this.up(e));
    scene.beforeRender.push(() => this.draw());
  }

  down(e) {
    if (!this.enabled || e.button !== 0 || this.drag) return;
    const hit = this.scene.pick(e.clientX, e.clientY);
    if (!hit) return;
    this.scene.controls.enabled = false;
    this.scene.canvas.setPointerCapture(e.pointerId);
    const normal = this.scene.camera.getWorldDirection(new THREE.Vector3());
    this.drag = {
      pointerId: e.pointerId,
      link: hit.link,
      local: hit.link.worldToLocal(hit.point.clone()),
      plane: new THREE.Plane().setFromNormalAndCoplanarPoint(normal, hit.point),
      cursor: hit.point.clone(),
      timer: setInterval(() => this.sendPush(), kRepeatInterval_ms),
    };
    this.sendPush();
  }

  move(e) {
    if (!this.drag || e.pointerId !== this.drag.pointerId) return;
    const rect = this.scene.canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(
      ((e.clientX - rect.left) / rect.width) * 2 - 1,
      -((e.clientY - rect.top) / rect.height) * 2 + 1);
    const raycaster = new THREE.Raycaster();
    raycaster.setFromCamera(ndc, this.scene.camera);
    const p = raycaster.ray.intersectPlane(this.drag.plane, new THREE.Vector3());
    if (p) this.drag.cursor.copy(p);
  }

  up(e) {
    if (!this.drag || e.pointerId !== this.drag.pointerId) return;
    clearInterval(this.drag.timer);
    this.drag = null;
    this.scene.controls.enabled = true;
    this.send({ type: 'command', name: 'push_end' });
    this.scene.pushArrow.visible = false;
    this.scene.invalidate();
    this.label.classList.add('hidden');
  }

  // The grabbed point in scene coordinates: it moves with the link.
  anchor() {
    return this.drag.link.localToWorld(this.drag.local.clone());
  }

  // The force in the simulation's world frame (N), clamped.
  force() {
    const dragWorld = this.scene.toWorldFrame(this.drag.cursor.clone().sub(this.anchor()));
    const f = dragWorld.multiplyScalar(this.gain_N_per_m);
    // Just under the limit: the server refuses a norm that rounds above it.
    const max = kMaxPushForce_N * (1 - 1e-9);
    if (f.length() > max) f.setLength(max);
    return f;
  }

  sendPush() {
    if (!this.drag) return;
    const f = this.force();
    const point = this.drag.local;
    this.send({
      type: 'command', name: 'push', body: this.drag.link.urdfName || this.drag.link.name,
      force: [f.x, f.y, f.z], point: [point.x, point.y, point.z],
    });
  }

  // Draws the push arrow; true while a link is held (the view redraws then).
  draw() {
    if (!this.drag) return false;
    const f = this.force();
    const arrow = this.scene.pushArrow;
    const root = this.scene.root;
    const length = f.length() / this.gain_N_per_m;
    if (length < 1e-4) {
      arrow.visible = false;
    } else {
      arrow.position.copy(root.worldToLocal(this.anchor()));
      arrow.setDirection(f.clone().normalize());
      arrow.setLength(length, Math.min(0.03, 0.3 * length), Math.min(0.018, 0.2 * length));
      arrow.visible = true;
    }
    this.label.textContent = `push ${this.drag.link.urdfName || this.drag.link.name}: ${f.length().toFixed(1)} N` +
      (f.length() >= kMaxPushForce_N * (1 - 1e-6) ? ' (max)' : '');
    this.label.classList.remove('hidden');
    return true;
  }
}
