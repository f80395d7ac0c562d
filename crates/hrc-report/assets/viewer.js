// The 3-D arm viewer of hrc's report.html (inlined by hrc-report, src/viewer.rs).
// Reads the JSON block #hrc-arm-data and draws it with the global HRC_THREE (three.js 0.187).
// World frame: z up. URL fragment "#t=SECONDS" or "#t=end" opens the viewer paused at that time.
// window.hrcViewer exposes the state for tests: ready, frames, tEnd, setFrame(k), setTime(t),
// frame(), screenBox(k) (the arm's box in canvas pixels at frame k), tipPixel(k) (the end
// effector in canvas pixels at frame k).
(function () {
  'use strict';
  const msg = document.getElementById('hrc-viewer-msg');
  const fail = (text) => {
    msg.hidden = false;
    msg.textContent = text;
    window.hrcViewer = { ready: false, error: text };
  };
  const T = window.HRC_THREE;
  if (!T) {
    fail('3-D viewer: the three.js bundle did not load.');
    return;
  }
  const d = JSON.parse(document.getElementById('hrc-arm-data').textContent);
  const nj = d.n_joints;
  const nf = d.t.length;
  const canvas = document.getElementById('hrc-viewer-canvas');
  let renderer;
  try {
    renderer = new T.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    fail('3-D viewer: WebGL is not available in this browser (' + e.message + ').');
    return;
  }
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  renderer.setClearColor(0xfafafa, 1);

  const V = (a, i) => new T.Vector3(a[3 * i], a[3 * i + 1], a[3 * i + 2]);
  const joint = (k, j) => V(d.joints, k * nj + j);

  // Bounds of everything drawn.
  const lo = new T.Vector3(Infinity, Infinity, Infinity);
  const hi = new T.Vector3(-Infinity, -Infinity, -Infinity);
  const grow = (p) => {
    lo.min(p);
    hi.max(p);
  };
  for (let k = 0; k < nf; k++) for (let j = 0; j < nj; j++) grow(joint(k, j));
  for (let i = 0; i < d.path.length / 3; i++) grow(V(d.path, i));
  grow(new T.Vector3(d.goal[0], d.goal[1], d.goal[2]));
  const center = lo.clone().add(hi).multiplyScalar(0.5);
  const size = Math.max(hi.x - lo.x, hi.y - lo.y, hi.z - lo.z, 1e-3);
  const radius = 0.018 * size;

  const scene = new T.Scene();
  scene.add(new T.AmbientLight(0xffffff, 1.2));
  const sun = new T.DirectionalLight(0xffffff, 2.0);
  sun.position.set(1, -2, 3);
  scene.add(sun);

  // The ground grid (three's GridHelper lies in its x-z plane: turn it into the world's x-y).
  // Cells of a round size (1, 2 or 5 × 10^k m), about a tenth of the scene; 2 × 8 cells each way.
  const raw = size / 10;
  const dec = Math.pow(10, Math.floor(Math.log10(raw)));
  const snap = [1, 2, 5, 10].map((m) => m * dec).find((c) => c >= raw);
  const grid = new T.GridHelper(16 * snap, 16, 0xb0b0b0, 0xe0e0e0);
  grid.rotation.x = Math.PI / 2;
  grid.position.set(Math.round(center.x / snap) * snap, Math.round(center.y / snap) * snap,
    d.planar ? 0 : Math.min(0, lo.z));
  scene.add(grid);

  // Planned path (dashed grey) and goal (red sphere).
  if (d.path.length >= 6) {
    const g = new T.BufferGeometry();
    g.setAttribute('position', new T.Float32BufferAttribute(d.path, 3));
    const line = new T.Line(g, new T.LineDashedMaterial({ color: 0x808080, dashSize: size / 60, gapSize: size / 90 }));
    line.computeLineDistances();
    scene.add(line);
  }
  const goal = new T.Mesh(new T.SphereGeometry(1.6 * radius, 24, 16),
    new T.MeshLambertMaterial({ color: 0xd62728, transparent: true, opacity: 0.8 }));
  goal.position.set(d.goal[0], d.goal[1], d.goal[2]);
  scene.add(goal);

  // End-effector trace (light blue), drawn up to the current frame.
  const traceGeom = new T.BufferGeometry();
  const tr = new Float32Array(3 * nf);
  for (let k = 0; k < nf; k++) joint(k, nj - 1).toArray(tr, 3 * k);
  traceGeom.setAttribute('position', new T.Float32BufferAttribute(tr, 3));
  scene.add(new T.Line(traceGeom, new T.LineBasicMaterial({ color: 0x6699ff })));

  // Links: capsules between consecutive joint origins (a rigid link keeps its length; the
  // capsule is stretched if the logged length changes). Joints: dark spheres. Base: grey block.
  const linkMat = new T.MeshLambertMaterial({ color: 0x1f4e9c });
  const jointMat = new T.MeshLambertMaterial({ color: 0x222222 });
  const links = [];
  for (let j = 0; j + 1 < nj; j++) {
    const len0 = joint(0, j).distanceTo(joint(0, j + 1));
    const mesh = new T.Mesh(new T.CapsuleGeometry(radius, Math.max(len0, 1e-6), 6, 16), linkMat);
    links.push({ mesh, len0 });
    scene.add(mesh);
  }
  const joints = [];
  for (let j = 0; j < nj; j++) {
    const s = new T.Mesh(new T.SphereGeometry(1.25 * radius, 20, 14), jointMat);
    joints.push(s);
    scene.add(s);
  }
  const base = new T.Mesh(new T.CylinderGeometry(3 * radius, 3.5 * radius, 2 * radius, 24),
    new T.MeshLambertMaterial({ color: 0x777777 }));
  base.rotation.x = Math.PI / 2;
  base.position.copy(joint(0, 0)).add(new T.Vector3(0, 0, -radius));
  scene.add(base);

  // End-effector frame and force arrow.
  const axLen = 0.09 * size;
  const axes = [0xd62728, 0x2ca02c, 0x1f77b4].map((c) => {
    const a = new T.ArrowHelper(new T.Vector3(1, 0, 0), new T.Vector3(), axLen, c, 0.3 * axLen, 0.15 * axLen);
    scene.add(a);
    return a;
  });
  const force = new T.ArrowHelper(new T.Vector3(1, 0, 0), new T.Vector3(), 1, 0xff7f0e);
  scene.add(force);

  const Y = new T.Vector3(0, 1, 0);
  let cur = 0;
  function setFrame(k) {
    k = Math.max(0, Math.min(nf - 1, Math.round(k)));
    cur = k;
    for (let j = 0; j < nj; j++) joints[j].position.copy(joint(k, j));
    links.forEach((l, j) => {
      const a = joint(k, j);
      const b = joint(k, j + 1);
      const dir = b.clone().sub(a);
      const len = dir.length();
      l.mesh.visible = l.len0 > 1e-6 && len > 1e-6;
      if (!l.mesh.visible) return;
      l.mesh.position.copy(a).add(b).multiplyScalar(0.5);
      l.mesh.quaternion.setFromUnitVectors(Y, dir.divideScalar(len));
      l.mesh.scale.set(1, len / l.len0, 1);
    });
    const tip = joint(k, nj - 1);
    for (let c = 0; c < 3; c++) {
      const r = d.rot;
      const o = 9 * k;
      axes[c].position.copy(tip);
      axes[c].setDirection(new T.Vector3(r[o + c], r[o + 3 + c], r[o + 6 + c]).normalize());
    }
    const f = V(d.force, k);
    const fl = f.length();
    force.visible = d.force_n_per_m > 0 && fl > 1e-9;
    if (force.visible) {
      const len = fl / d.force_n_per_m;
      force.position.copy(tip);
      force.setDirection(f.divideScalar(fl));
      force.setLength(len, Math.min(0.25 * len, 0.06 * size), Math.min(0.12 * len, 0.03 * size));
    }
    traceGeom.setDrawRange(0, k + 1);
    slider.value = String(k);
    out.textContent = 't = ' + d.t[k].toFixed(2) + ' s';
    render();
  }

  // Camera: a planar run looks at its plane from +z; a spatial one from the front-right, z up.
  const camera = new T.PerspectiveCamera(40, 16 / 9, size / 100, size * 100);
  camera.up.set(0, d.planar ? 1 : 0, d.planar ? 0 : 1);
  // Far enough for the bounding sphere to fit the 40° field of view, with a little room.
  const dist = (1.1 * 0.5 * hi.distanceTo(lo)) / Math.sin((20 * Math.PI) / 180);
  const view = d.planar ? new T.Vector3(0, 0, 1) : new T.Vector3(1.0, -1.3, 0.8).normalize();
  camera.position.copy(center).addScaledVector(view, dist);
  const controls = new T.OrbitControls(camera, canvas);
  controls.target.copy(center);
  controls.update();
  controls.addEventListener('change', () => render());

  function resize() {
    const w = canvas.clientWidth || 960;
    const h = canvas.clientHeight || 540;
    renderer.setSize(w, h, false);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
  }
  function render() {
    resize();
    renderer.render(scene, camera);
  }
  window.addEventListener('resize', render);

  // Controls: slider, play/pause; playback follows the logged time.
  const slider = document.getElementById('hrc-viewer-time');
  const out = document.getElementById('hrc-viewer-t');
  const play = document.getElementById('hrc-viewer-play');
  slider.max = String(nf - 1);
  slider.addEventListener('input', () => {
    stop();
    setFrame(Number(slider.value));
  });
  let playing = false;
  let t0wall = 0;
  let t0 = 0;
  function frameAt(t) {
    let k = 0;
    while (k + 1 < nf && d.t[k + 1] <= t) k++;
    return k;
  }
  function tick(now) {
    if (!playing) return;
    const t = t0 + (now - t0wall) / 1000;
    if (t >= d.t[nf - 1]) {
      setFrame(nf - 1);
      stop();
      return;
    }
    setFrame(frameAt(t));
    requestAnimationFrame(tick);
  }
  function stop() {
    playing = false;
    play.textContent = 'play';
  }
  play.addEventListener('click', () => {
    if (playing) {
      stop();
      return;
    }
    if (cur >= nf - 1) setFrame(0);
    playing = true;
    play.textContent = 'pause';
    t0 = d.t[cur];
    t0wall = performance.now();
    requestAnimationFrame(tick);
  });

  function setTime(t) {
    stop();
    setFrame(frameAt(t));
  }
  // A world point in canvas pixels (x right, y down).
  function pixel(p) {
    const q = p.clone().project(camera);
    return [((q.x + 1) / 2) * canvas.width, ((1 - q.y) / 2) * canvas.height];
  }
  // The arm's box in canvas pixels at frame k (joint origins projected).
  function screenBox(k) {
    const b = [Infinity, Infinity, -Infinity, -Infinity];
    for (let j = 0; j < nj; j++) {
      const [x, y] = pixel(joint(k, j));
      b[0] = Math.min(b[0], x);
      b[1] = Math.min(b[1], y);
      b[2] = Math.max(b[2], x);
      b[3] = Math.max(b[3], y);
    }
    return b;
  }
  const m = /[#&]t=([^&]+)/.exec(window.location.hash);
  const start = m ? (m[1] === 'end' ? d.t[nf - 1] : Number(m[1])) : d.t[0];
  setTime(Number.isFinite(start) ? start : d.t[0]);
  window.hrcViewer = {
    ready: true,
    frames: nf,
    tEnd: d.t[nf - 1],
    setFrame,
    setTime,
    frame: () => cur,
    screenBox,
    tipPixel: (k) => pixel(joint(k, nj - 1)),
  };
})();
