// view.html: draws a hitask run from the data block "hitask-data" (written by view_page.cpp)
// with three.js (THREE, OrbitControls) and plain 2D canvases for the plots.
(function () {
  'use strict';
  var data = JSON.parse(document.getElementById('hitask-data').textContent);
  var frames = data.frames;
  var links = data.links;
  var end = data.plots.end;
  var palette = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#8c564b',
    '#e377c2', '#7f7f7f', '#bcbd22'];
  var colorOf = function (k) { return k < 0 ? '#555' : palette[k % palette.length]; };
  if (window.__hitaskEarlyErrors) {
    var box = document.getElementById('errors');
    box.hidden = false; box.textContent += window.__hitaskEarlyErrors;
  }
  document.getElementById('title').textContent =
    data.title + ' (' + data.robot + ', ' + data.solver + ')';
  document.title = 'hitask: ' + data.title;

  // ---- 3D scene ----------------------------------------------------------------------------
  var sceneBox = document.getElementById('scene');
  var renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setClearColor(0xf4f5f7);
  sceneBox.insertBefore(renderer.domElement, sceneBox.firstChild);
  var scene = new THREE.Scene();
  var camera = new THREE.PerspectiveCamera(40, 1, 0.01, 100);
  camera.up.set(0, 0, 1);  // robotics convention: z up
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 0.75));
  var sun = new THREE.DirectionalLight(0xffffff, 0.6);
  sun.position.set(2, -3, 4);
  scene.add(sun);

  // The pose of link l (1..) in frame i of series 'q' or 'q_v'; link 0, the base, is fixed.
  function linkPose(series, i, l, position, quaternion) {
    if (l === 0) { position.set(0, 0, 0); quaternion.set(0, 0, 0, 1); return; }
    var f = frames[series][i], o = 7 * (l - 1);
    position.set(f[o], f[o + 1], f[o + 2]);
    quaternion.set(f[o + 3], f[o + 4], f[o + 5], f[o + 6]).normalize();
  }

  // The size of the robot sets the capsule radius, the axes and the camera distance.
  var bounds = new THREE.Box3(new THREE.Vector3(), new THREE.Vector3());
  var p = new THREE.Vector3(), r = new THREE.Quaternion();
  for (var i = 0; i < frames.t.length; i++) {
    for (var l = 1; l < links.length; l++) { linkPose('q', i, l, p, r); bounds.expandByPoint(p); }
  }
  var reach = Math.max(bounds.getSize(new THREE.Vector3()).length(), 0.2);
  var radius = Math.min(Math.max(0.045 * reach, 0.01), 0.1);

  var hasVisual = links.map(function () { return false; });
  data.visuals.forEach(function (v) { hasVisual[v.link] = true; });
  var children = links.map(function () { return []; });
  links.forEach(function (link, l) { if (link.parent >= 0) children[link.parent].push(l); });

  function primitive(v) {
    var g;
    if (v.kind === 'box') g = new THREE.BoxBufferGeometry(v.size[0], v.size[1], v.size[2]);
    else if (v.kind === 'sphere') g = new THREE.SphereBufferGeometry(v.size[0], 24, 16);
    else {  // URDF cylinders run along z, three.js's along y
      g = new THREE.CylinderBufferGeometry(v.size[0], v.size[0], v.size[1], 24);
      g.rotateX(Math.PI / 2);
    }
    return g;
  }

  // One robot: a group per link (placed at its frame every time step) holding its URDF
  // primitives, and a capsule from each link without primitives to each of its children.
  // `grow` scales the capsules: the ghost is a slightly wider shell around the robot, so that
  // where q_v and q agree it does not flicker against the robot's surface.
  function makeRobot(material, withAxes, grow) {
    var robot = { groups: [], capsules: [], meshes: [] };
    var rr = radius * grow;
    links.forEach(function (link, l) {
      var group = new THREE.Group();
      group.name = link.name;
      scene.add(group);
      robot.groups.push(group);
      if (!hasVisual[l]) group.add(new THREE.Mesh(new THREE.SphereBufferGeometry(rr * 1.1, 20, 14), material));
    });
    data.visuals.forEach(function (v) {
      var mesh = new THREE.Mesh(primitive(v), material);
      mesh.scale.setScalar(grow);
      mesh.position.set(v.pose[0], v.pose[1], v.pose[2]);
      mesh.quaternion.set(v.pose[3], v.pose[4], v.pose[5], v.pose[6]);
      robot.groups[v.link].add(mesh);
    });
    var rod = new THREE.CylinderBufferGeometry(rr, rr, 1, 20);
    links.forEach(function (link, l) {
      if (hasVisual[l]) return;
      children[l].forEach(function (c) {
        var mesh = new THREE.Mesh(rod, material);
        scene.add(mesh);
        robot.capsules.push({ mesh: mesh, from: l, to: c });
      });
    });
    if (withAxes) {
      data.tools.forEach(function (t) { robot.groups[t].add(new THREE.AxesHelper(0.12 * reach)); });
    }
    return robot;
  }

  // Phong shades per pixel (Lambert per vertex streaks along the long capsules).
  var physical = makeRobot(new THREE.MeshPhongMaterial({ color: 0xe8741c, shininess: 8 }), true, 1);
  var ghost = makeRobot(new THREE.MeshPhongMaterial({ shininess: 8,
    color: 0x3a6fd8, transparent: true, opacity: 0.25, depthWrite: false }), false, 1.18);
  function showGhost(on) {
    ghost.groups.forEach(function (g) { g.visible = on; });
    ghost.capsules.forEach(function (c) { c.mesh.userData.hidden = !on; });
  }

  var a = new THREE.Vector3(), b = new THREE.Vector3(), up = new THREE.Vector3(0, 1, 0);
  function place(robot, series, i) {
    robot.groups.forEach(function (group, l) { linkPose(series, i, l, group.position, group.quaternion); });
    robot.capsules.forEach(function (c) {
      a.copy(robot.groups[c.from].position);
      b.copy(robot.groups[c.to].position);
      var length = a.distanceTo(b);
      c.mesh.visible = length > 1e-4 && !c.mesh.userData.hidden;
      if (!c.mesh.visible) return;
      c.mesh.position.copy(a).add(b).multiplyScalar(0.5);
      c.mesh.quaternion.setFromUnitVectors(up, b.sub(a).normalize());
      c.mesh.scale.set(1, length, 1);
    });
  }

  // Environment: the floor grid, contact planes and boxes, the task boxes on the tool point.
  var extent = Math.max(1.5, 1.3 * reach);
  var grid = new THREE.GridHelper(2 * extent, 20, 0xb0b4ba, 0xd4d7db);
  grid.rotation.x = Math.PI / 2;
  scene.add(grid);
  var centre = bounds.getCenter(new THREE.Vector3());
  var wallMaterial = new THREE.MeshLambertMaterial({ color: 0x8a8f98, transparent: true,
    opacity: 0.35, side: THREE.DoubleSide, depthWrite: false });
  data.planes.forEach(function (plane) {
    var n = new THREE.Vector3().fromArray(plane.normal).normalize();
    var point = new THREE.Vector3().fromArray(plane.point);
    var mesh = new THREE.Mesh(new THREE.PlaneBufferGeometry(1.2 * reach, 1.2 * reach), wallMaterial);
    // Centred where the robot is, so that a wall shows next to the arm that touches it.
    mesh.position.copy(centre).addScaledVector(n, point.clone().sub(centre).dot(n));
    mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), n);
    scene.add(mesh);
    scene.add(new THREE.LineSegments(new THREE.EdgesGeometry(mesh.geometry),
      new THREE.LineBasicMaterial({ color: 0x6a6f78 })).copy(mesh, false));
  });
  function boxBetween(lo, hi) {
    var g = new THREE.BoxBufferGeometry(hi.x - lo.x, hi.y - lo.y, hi.z - lo.z);
    g.translate((lo.x + hi.x) / 2, (lo.y + hi.y) / 2, (lo.z + hi.z) / 2);
    return g;
  }
  data.boxes.forEach(function (box) {
    var g = boxBetween(new THREE.Vector3().fromArray(box.min), new THREE.Vector3().fromArray(box.max));
    scene.add(new THREE.Mesh(g, wallMaterial));
    scene.add(new THREE.LineSegments(new THREE.EdgesGeometry(g), new THREE.LineBasicMaterial({ color: 0x6a6f78 })));
  });
  data.regions.forEach(function (region) {
    // An axis without bounds spans the scene.
    var lo = new THREE.Vector3(), hi = new THREE.Vector3();
    for (var k = 0; k < 3; k++) {
      lo.setComponent(k, region.min[k] === null ? -extent : region.min[k]);
      hi.setComponent(k, region.max[k] === null ? extent : region.max[k]);
    }
    if (region.band) {
      scene.add(new THREE.LineSegments(new THREE.EdgesGeometry(boxBetween(lo, hi)),
        new THREE.LineBasicMaterial({ color: 0x14a04a })));
    } else {  // a target point: a small cross
      var s = 0.04 * reach, c = lo, g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.Float32BufferAttribute([c.x - s, c.y, c.z, c.x + s, c.y, c.z,
        c.x, c.y - s, c.z, c.x, c.y + s, c.z, c.x, c.y, c.z - s, c.x, c.y, c.z + s], 3));
      scene.add(new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: 0x14a04a })));
    }
  });
  // The path of the tool over the whole run.
  var tool = data.tools[0], path = [];
  for (i = 0; i < frames.t.length; i++) { linkPose('q', i, tool, p, r); path.push(p.x, p.y, p.z); }
  var pathGeometry = new THREE.BufferGeometry();
  pathGeometry.setAttribute('position', new THREE.Float32BufferAttribute(path, 3));
  scene.add(new THREE.Line(pathGeometry, new THREE.LineBasicMaterial({ color: 0x999999 })));
  // Pushes: an arrow towards the tool, 1 cm per newton, its tip just outside the capsule.
  var arrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.1, 0xd62020);
  arrow.visible = false;
  scene.add(arrow);

  document.getElementById('legend').innerHTML =
    '<span style="background:#e8741c"></span>robot q' +
    '<span style="background:#3a6fd8;opacity:0.5"></span>virtual robot q_v' +
    (data.regions.length ? '<span style="background:#14a04a"></span>task bounds' : '') +
    (data.planes.length || data.boxes.length ? '<span style="background:#8a8f98"></span>obstacles' : '') +
    (frames.push.some(function (f) { return f; }) ? '<span style="background:#d62020"></span>push' : '');

  camera.position.copy(centre).add(new THREE.Vector3(1.1, -1.5, 0.75).normalize().multiplyScalar(1.9 * reach));
  var controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre);
  controls.update();

  // ---- time --------------------------------------------------------------------------------
  var slider = document.getElementById('slider');
  slider.max = String(frames.t[frames.t.length - 1]);
  var current = 0, now = 0;

  function frameAt(t) {  // the last frame at or before t
    var lo = 0, hi = frames.t.length - 1;
    while (lo < hi) {
      var mid = (lo + hi + 1) >> 1;
      if (frames.t[mid] <= t + 1e-9) lo = mid; else hi = mid - 1;
    }
    return lo;
  }

  function render() {
    renderer.render(scene, camera);
  }

  function setTime(t) {
    now = Math.min(Math.max(t, 0), frames.t[frames.t.length - 1]);
    current = frameAt(now);
    place(physical, 'q', current);
    place(ghost, 'q_v', current);
    var f = frames.push[current];
    arrow.visible = !!f;
    if (f) {
      var force = new THREE.Vector3().fromArray(f), length = 0.01 * force.length();
      var dir = force.clone().normalize();
      arrow.position.copy(physical.groups[tool].position).addScaledVector(dir, -length - 1.6 * radius);
      arrow.setDirection(dir);
      arrow.setLength(length, Math.min(0.3 * length, 0.05), Math.min(0.15 * length, 0.03));
    }
    slider.value = String(now);
    document.getElementById('time').textContent =
      't = ' + frames.t[current].toFixed(3) + ' / ' + frames.t[frames.t.length - 1].toFixed(2) + ' s';
    markers.forEach(function (m) { m(); });
    render();
    report();
  }

  // For tests and scripts: the frame shown and where the robot is on screen (CSS pixels).
  function report() {
    var rect = renderer.domElement.getBoundingClientRect();
    var x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity, v = new THREE.Vector3();
    physical.groups.forEach(function (g) {
      v.copy(g.position).project(camera);
      var x = rect.left + (v.x + 1) / 2 * rect.width, y = rect.top + (1 - v.y) / 2 * rect.height;
      x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
    });
    var status = document.getElementById('status');
    status.setAttribute('data-t', frames.t[current].toFixed(4));
    status.setAttribute('data-robot-box', [x0, y0, x1, y1].map(Math.round).join(','));
    status.setAttribute('data-ready', '1');
  }

  function resize() {
    var w = sceneBox.clientWidth, h = sceneBox.clientHeight;
    renderer.setSize(w, h);
    camera.aspect = w / Math.max(h, 1);
    camera.updateProjectionMatrix();
    render();
  }

  // ---- plots -------------------------------------------------------------------------------
  var markers = [];
  var plotBox = document.getElementById('plots');
  var plotT = data.plots.t;
  function valueAt(s, k, hi) {
    if ('value' in s) return s.value;
    return hi ? s.hi[k] : s.lo[k];
  }
  function makePlot(panel) {
    var div = document.createElement('div');
    div.className = 'plot';
    var name = document.createElement('div');
    name.className = 'name';
    name.textContent = panel.title + ' [' + panel.unit + ']  ' + panel.series
      .filter(function (s) { return !s.bound; }).map(function (s) { return s.name; }).join(', ');
    var canvas = document.createElement('canvas'), marker = document.createElement('canvas');
    marker.className = 'marker';
    div.appendChild(name); div.appendChild(canvas); div.appendChild(marker);
    plotBox.appendChild(div);
    var lo = Infinity, hi = -Infinity;
    panel.series.forEach(function (s) {
      for (var k = 0; k < plotT.length; k++) {
        var v0 = valueAt(s, k, false), v1 = valueAt(s, k, true);
        if (v0 !== null && isFinite(v0)) lo = Math.min(lo, v0);
        if (v1 !== null && isFinite(v1)) hi = Math.max(hi, v1);
      }
    });
    if (!(lo <= hi)) { lo = -1; hi = 1; }
    if (hi - lo < 1e-9) { lo -= 0.5; hi += 0.5; }
    var pad = 0.06 * (hi - lo); lo -= pad; hi += pad;
    var left = 46, W = 0, H = 0, ratio = window.devicePixelRatio || 1;
    var X = function (t) { return left + (W - left - 6) * t / end; };
    var Y = function (v) { return 4 + (H - 18) * (hi - v) / (hi - lo); };
    function draw() {
      W = plotBox.clientWidth; H = 112;
      [canvas, marker].forEach(function (c) {
        c.width = W * ratio; c.height = H * ratio; c.style.height = H + 'px'; c.style.width = W + 'px';
      });
      var g = canvas.getContext('2d');
      g.setTransform(ratio, 0, 0, ratio, 0, 0);
      g.font = '10px sans-serif'; g.fillStyle = '#555'; g.strokeStyle = '#ccc'; g.lineWidth = 1;
      g.strokeRect(left, 4, W - left - 6, H - 18);
      [lo + pad, (lo + hi) / 2, hi - pad].forEach(function (v) {
        var text = v !== 0 && Math.abs(v) < 1e-2 ? v.toExponential(1) : v.toPrecision(3);
        g.fillText(text, 2, Y(v) + 3);
      });
      for (var s = 0; s <= Math.floor(end); s += Math.max(1, Math.ceil(end / 12))) g.fillText(String(s), X(s) - 3, H - 3);
      panel.series.forEach(function (s) {
        g.strokeStyle = colorOf(s.color);
        g.setLineDash(s.bound ? [3, 3] : []);
        g.lineWidth = s.bound ? 1 : 1.3;
        g.beginPath();
        var pen = false;
        // Each bucket is drawn from its minimum to its maximum, so spikes stay visible.
        for (var k = 0; k < plotT.length; k++) {
          var v0 = valueAt(s, k, false), v1 = valueAt(s, k, true), x = X(plotT[k]);
          if (v0 === null || v1 === null) { pen = false; continue; }
          if (pen) g.lineTo(x, Y(v0)); else g.moveTo(x, Y(v0));
          g.lineTo(x, Y(v1));
          pen = true;
        }
        if ('value' in s && s.value !== null) g.lineTo(X(end), Y(s.value));
        g.stroke();
      });
      g.setLineDash([]);
      drawMarker();
    }
    function drawMarker() {
      var g = marker.getContext('2d');
      g.setTransform(ratio, 0, 0, ratio, 0, 0);
      g.clearRect(0, 0, W, H);
      g.strokeStyle = '#000'; g.lineWidth = 1;
      g.beginPath(); g.moveTo(X(now), 4); g.lineTo(X(now), H - 14); g.stroke();
    }
    function seek(e) {
      var rect = canvas.getBoundingClientRect();
      stop();
      setTime((e.clientX - rect.left - left) / (W - left - 6) * end);
    }
    canvas.addEventListener('mousedown', function (e) { seek(e); dragging = seek; });
    markers.push(drawMarker);
    return draw;
  }
  var dragging = null;
  window.addEventListener('mousemove', function (e) { if (dragging) dragging(e); });
  window.addEventListener('mouseup', function () { dragging = null; });
  var plots = data.plots.panels.map(makePlot);

  // ---- playback ----------------------------------------------------------------------------
  var playing = false, last = 0;
  var button = document.getElementById('play'), speed = document.getElementById('speed');
  function tick(stamp) {
    if (!playing) return;
    now += (stamp - last) / 1000 * Number(speed.value);
    last = stamp;
    if (now >= frames.t[frames.t.length - 1]) { setTime(now); stop(); return; }
    setTime(now);
    requestAnimationFrame(tick);
  }
  function start() {
    if (now >= frames.t[frames.t.length - 1]) now = 0;
    playing = true; button.textContent = 'pause';
    last = performance.now();
    requestAnimationFrame(tick);
  }
  function stop() { playing = false; button.textContent = 'play'; }
  button.addEventListener('click', function () { if (playing) stop(); else start(); });
  slider.addEventListener('input', function () { stop(); setTime(Number(slider.value)); });
  controls.addEventListener('change', render);
  document.getElementById('ghost').addEventListener('change', function (e) {
    showGhost(e.target.checked);
    setTime(now);
  });

  // #t=3.0 in the address opens the page at that time.
  function fromHash() {
    var m = /(?:^|[#&])t=([0-9.eE+-]+)/.exec(window.location.hash);
    if (m) { stop(); setTime(Number(m[1])); }
  }
  window.addEventListener('hashchange', fromHash);
  window.addEventListener('resize', function () { resize(); plots.forEach(function (d) { d(); }); });
  resize();
  plots.forEach(function (d) { d(); });
  setTime(0);
  fromHash();
})();
