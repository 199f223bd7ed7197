// secc report: draws the data of `secc-data` with three.js. The page loader replaces the two
// import specifiers below with blob URLs of the inlined scripts.
import * as THREE from '__THREE__';
import { OrbitControls } from '__ORBIT__';

const BACKGROUND = '#f7f7f4';

function vec(a) { return new THREE.Vector3(a[0], a[1], a[2]); }

function fmt(a) { return '(' + a.map(function (x) { return x.toFixed(3); }).join(', ') + ')'; }

function el(tag, props, children) {
  const e = document.createElement(tag);
  const p = Object.assign({}, props || {});
  Object.assign(e.dataset, p.dataset || {});
  delete p.dataset;
  Object.assign(e, p);
  (children || []).forEach(function (c) { e.append(c); });
  return e;
}

// A shape in its object's frame; secc's cylinders stand on local z, three's on y.
function shapeGeometry(shape) {
  switch (shape.kind) {
    case 'box': return new THREE.BoxGeometry(2 * shape.half[0], 2 * shape.half[1], 2 * shape.half[2]);
    case 'sphere': return new THREE.SphereGeometry(shape.radius, 40, 20);
    case 'cylinder': {
      const g = new THREE.CylinderGeometry(shape.radius, shape.radius, 2 * shape.half_height, 48);
      g.rotateX(Math.PI / 2);
      return g;
    }
    default: {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.Float32BufferAttribute(shape.vertices, 3));
      g.setIndex(shape.triangles);
      const flat = g.toNonIndexed();
      flat.computeVertexNormals();
      return flat;
    }
  }
}

// One object: its points (a cloud) or its shape, and the materials a highlight changes.
function objectNode(o, pointSize) {
  const colour = new THREE.Color(o.colour);
  const group = new THREE.Group();
  const materials = [];
  if (o.points) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(o.points, 3));
    const m = new THREE.PointsMaterial({ color: colour, size: pointSize, transparent: true });
    materials.push(m);
    group.add(new THREE.Points(g, m));
  } else if (o.shape) {
    const g = shapeGeometry(o.shape);
    const m = new THREE.MeshLambertMaterial({ color: colour, transparent: true });
    const edges = new THREE.LineBasicMaterial({ color: colour.clone().multiplyScalar(0.55), transparent: true });
    materials.push(m, edges);
    const mesh = new THREE.Mesh(g, m);
    mesh.add(new THREE.LineSegments(new THREE.EdgesGeometry(g, 30), edges));
    mesh.position.fromArray(o.position);
    mesh.quaternion.fromArray(o.quaternion);
    group.add(mesh);
  }
  return { data: o, group: group, materials: materials };
}

// Drawn over the objects, so that what lies inside them (centres, cones) stays visible.
function overlay(object, order) {
  object.renderOrder = order;
  object.traverse(function (c) {
    if (c.material) { c.material.depthTest = false; c.material.transparent = true; }
  });
  return object;
}

function arrow(from, to, colour, head) {
  const d = to.clone().sub(from);
  const length = d.length();
  if (length < 1e-9) return new THREE.Group();
  return overlay(new THREE.ArrowHelper(d.normalize(), from, length, colour, head * length, 0.5 * head * length), 5);
}

function line(points, colour, dashed) {
  const g = new THREE.BufferGeometry().setFromPoints(points);
  const m = dashed
    ? new THREE.LineDashedMaterial({ color: colour, dashSize: 0.01, gapSize: 0.008 })
    : new THREE.LineBasicMaterial({ color: colour });
  const l = new THREE.Line(g, m);
  if (dashed) l.computeLineDistances();
  return overlay(l, 4);
}

// A blocked cone: apex at `apex`, around `axis`, its slant `reach` long (so that wide cones of
// the reasoner's 80° stay near the main), with its rim drawn to tell cones apart.
function cone(apex, axis, halfAngleDeg, reach) {
  const a = THREE.MathUtils.degToRad(halfAngleDeg);
  const length = reach * Math.cos(a);
  const radius = reach * Math.sin(a);
  const g = new THREE.ConeGeometry(radius, length, 48, 1, true);
  g.translate(0, -length / 2, 0);
  const m = new THREE.MeshBasicMaterial({ color: '#d03030', opacity: 0.13, transparent: true, side: THREE.DoubleSide, depthWrite: false });
  const mesh = new THREE.Mesh(g, m);
  const rim = [];
  for (let i = 0; i <= 64; i++) {
    const t = i / 64 * 2 * Math.PI;
    rim.push(new THREE.Vector3(radius * Math.cos(t), -length, radius * Math.sin(t)));
  }
  mesh.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(rim), new THREE.LineBasicMaterial({ color: '#b02020' })));
  mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, -1, 0), vec(axis).normalize());
  mesh.position.copy(apex);
  return overlay(mesh, 3);
}

function ball(at, radius, colour) {
  const m = new THREE.MeshBasicMaterial({ color: colour });
  const b = new THREE.Mesh(new THREE.SphereGeometry(radius, 16, 8), m);
  b.position.copy(at);
  return overlay(b, 6);
}

// A horizontal direction (perpendicular to up) to look from.
function across(up) {
  const axes = [new THREE.Vector3(1, 0, 0), new THREE.Vector3(0, 1, 0), new THREE.Vector3(0, 0, 1)];
  axes.sort(function (a, b) { return Math.abs(a.dot(up)) - Math.abs(b.dot(up)); });
  return axes[0].clone().addScaledVector(up, -axes[0].dot(up)).normalize();
}

function directionsPanel(section, d, main) {
  section.append(el('h2', { textContent: 'Free directions of ' + main }));
  const best = d.best_free ? fmt(d.best_free) : 'none';
  section.append(el('p', { textContent: (100 * d.free_fraction).toFixed(1) + '% of directions free; best free ' + best + '; blocked cones of ' + d.blocked_half_angle_deg + '°' }));
  const rows = d.neighbours.map(function (n) {
    return el('tr', { dataset: { objects: main + ' ' + n.id } }, [
      el('td', { textContent: n.id }),
      el('td', { textContent: (1000 * n.distance).toFixed(1) + ' mm' }),
      el('td', { textContent: n.clusters.length + ' blocked' }),
      el('td', { textContent: n.best_free ? 'best free ' + fmt(n.best_free) : 'no free direction' })]);
  });
  section.append(el('table', { id: 'neighbours' }, [el('tbody', {}, rows)]));
}

function planPanel(section, data) {
  section.append(el('h2', { textContent: 'Plan: ' + data.action }));
  if (!data.plan) {
    section.append(el('p', { textContent: data.note || 'not planned' }));
    return;
  }
  section.append(el('ol', {}, data.plan.steps.map(function (s) {
    return el('li', { textContent: s.primitive + (s.poses.length ? ' — ' + s.poses.length + (s.poses.length === 1 ? ' pose' : ' poses') : '') });
  })));
  const v = data.plan.verification;
  if (!v) return;
  section.append(el('p', { textContent: 'verification: ' + (v.passed ? 'passed' : 'failed') + ' (' + v.agreement + ')' + (v.first_problem ? ': ' + v.first_problem : '') }));
  const rows = v.rows.map(function (r) {
    return el('tr', { dataset: { objects: r.objects } }, [
      el('td', { textContent: r.objects }),
      el('td', { textContent: r.expected.join(' ') }),
      el('td', { textContent: r.observed.join(' ') })]);
  });
  section.append(el('table', { id: 'sec' }, [
    el('thead', {}, [el('tr', {}, [el('th', { textContent: 'row' }), el('th', { textContent: 'expected' }), el('th', { textContent: 'observed' })])]),
    el('tbody', {}, rows)]));
}

export function start() {
  const data = JSON.parse(document.getElementById('secc-data').textContent);
  const view = document.getElementById('view');
  const canvas = document.getElementById('canvas');
  const labels = document.getElementById('labels');
  const up = vec(data.up).normalize();

  const renderer = new THREE.WebGLRenderer({ canvas: canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(BACKGROUND);
  const sky = new THREE.HemisphereLight(0xffffff, 0x807868, 2.2);
  sky.position.copy(up);
  scene.add(sky);

  // The scene's size first: point sizes, arrows and cones scale with it.
  const nodes = new Map();
  data.objects.forEach(function (o) { nodes.set(o.id, objectNode(o, 0.005)); });
  const box = new THREE.Box3();
  nodes.forEach(function (n) { scene.add(n.group); box.expandByObject(n.group); });
  if (box.isEmpty()) box.set(new THREE.Vector3(-1, -1, -1), new THREE.Vector3(1, 1, 1));
  const sphere = box.getBoundingSphere(new THREE.Sphere());
  const size = Math.max(sphere.radius, 1e-3);
  nodes.forEach(function (n) { n.materials.forEach(function (m) { if (m.isPointsMaterial) m.size = size / 140; }); });

  const sun = new THREE.DirectionalLight(0xffffff, 1.2);
  sun.position.copy(sphere.center).addScaledVector(up, 3 * size).addScaledVector(across(up), size);
  scene.add(sun);

  const centre = function (id) {
    const n = nodes.get(id);
    return n && n.data.centre ? vec(n.data.centre) : null;
  };
  // Where an object's label sits: the top of its box along up.
  const anchors = new Map();
  nodes.forEach(function (n, id) {
    const b = new THREE.Box3().setFromObject(n.group);
    if (b.isEmpty()) return;
    const s = b.getSize(new THREE.Vector3());
    const reach = Math.abs(up.x) * s.x + Math.abs(up.y) * s.y + Math.abs(up.z) * s.z;
    anchors.set(id, b.getCenter(new THREE.Vector3()).addScaledVector(up, reach / 2));
  });

  // The touch graph: an arrow from each object to what it rests on, dashes for side contacts.
  data.supports.forEach(function (p) {
    const a = centre(p[0]); const b = anchors.get(p[1]);
    if (a && b) scene.add(arrow(a, b, '#333333', 0.12));
  });
  data.contacts.forEach(function (p) {
    const a = centre(p[0]); const b = centre(p[1]);
    if (a && b) scene.add(line([a, b], '#666666', true));
  });

  const main = centre(data.main);
  const mainNode = nodes.get(data.main);
  const mainSize = mainNode ? new THREE.Box3().setFromObject(mainNode.group).getBoundingSphere(new THREE.Sphere()).radius : 0;
  const reach = Math.min(Math.max(2.2 * mainSize, size * 0.04), size * 0.3);
  if (data.directions && main) {
    data.directions.neighbours.forEach(function (n) {
      n.clusters.forEach(function (c) { scene.add(cone(main, c.direction, data.directions.blocked_half_angle_deg, reach)); });
      if (n.best_free) scene.add(arrow(main, main.clone().addScaledVector(vec(n.best_free), reach * 1.1), '#2e9e4f', 0.15));
    });
    if (data.directions.best_free) scene.add(arrow(main, main.clone().addScaledVector(vec(data.directions.best_free), reach * 1.6), '#0b6b2a', 0.12));
    directionsPanel(document.getElementById('directions'), data.directions, data.main);
  }

  const markers = [];
  if (data.action) {
    // The action asked for comes first in the panel, under the title.
    const plan = document.getElementById('plan');
    planPanel(plan, data);
    document.querySelector('#panel h1').after(plan);
  }
  if (data.plan) {
    const path = [];
    if (data.plan.start) path.push(vec(data.plan.start));
    data.plan.steps.forEach(function (s) { s.poses.forEach(function (p) { path.push(vec(p)); }); });
    if (path.length > 1) scene.add(line(path, '#f07800', false));
    path.forEach(function (p) { scene.add(ball(p, size / 150, '#f07800')); });
    const v = data.plan.verification;
    (v ? v.changes : []).forEach(function (c) {
      const at = vec(c.at);
      scene.add(ball(at, size / 90, '#c0188c'));
      markers.push({ at: at, div: labels.appendChild(el('div', { className: 'label change', textContent: c.objects + ': ' + c.from + '→' + c.to })) });
    });
  }

  const tags = new Map();
  anchors.forEach(function (at, id) {
    const n = nodes.get(id);
    const div = el('div', { className: 'label' + (id === data.main ? ' main' : ''), textContent: n.data.name });
    div.style.borderLeftColor = n.data.colour;
    labels.append(div);
    tags.set(id, div);
    markers.push({ at: at, div: div });
  });

  const camera = new THREE.PerspectiveCamera(40, 1, size / 200, size * 50);
  camera.up.copy(up);
  const side = new THREE.Vector3().crossVectors(up, across(up));
  const distance = size / Math.sin(THREE.MathUtils.degToRad(20)) * 0.8;
  camera.position.copy(sphere.center).addScaledVector(side.negate().addScaledVector(up, 0.75).addScaledVector(across(up), 0.2).normalize(), distance);
  const controls = new OrbitControls(camera, canvas);
  controls.target.copy(sphere.center);
  controls.update();

  const project = new THREE.Vector3();
  function render() {
    renderer.render(scene, camera);
    const w = canvas.clientWidth; const h = canvas.clientHeight;
    markers.forEach(function (m) {
      project.copy(m.at).project(camera);
      const hidden = project.z > 1 || Math.abs(project.x) > 1.2 || Math.abs(project.y) > 1.2;
      m.div.style.display = hidden ? 'none' : '';
      m.div.style.left = ((project.x + 1) / 2 * w).toFixed(1) + 'px';
      m.div.style.top = ((1 - project.y) / 2 * h).toFixed(1) + 'px';
    });
  }
  function resize() {
    const w = Math.max(view.clientWidth, 1); const h = Math.max(view.clientHeight, 1);
    renderer.setSize(w, h, false);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    render();
  }
  controls.addEventListener('change', render);
  window.addEventListener('resize', resize);

  // A click on a row with `data-objects` shows those objects and fades the others.
  let selected = null;
  function highlight(row) {
    if (selected) selected.classList.remove('selected');
    selected = row === selected ? null : row;
    if (selected) selected.classList.add('selected');
    const ids = selected ? selected.dataset.objects.split(' ').filter(Boolean) : null;
    nodes.forEach(function (n, id) {
      const on = !ids || ids.indexOf(id) >= 0;
      n.materials.forEach(function (m) { m.opacity = on ? 1 : 0.15; m.depthWrite = on; });
      const tag = tags.get(id);
      if (tag) tag.classList.toggle('dim', !on);
    });
    render();
  }
  document.getElementById('panel').addEventListener('click', function (e) {
    const row = e.target.closest('[data-objects]');
    if (row) highlight(row);
  });

  // `report.html#select=cut` opens with that verdict's objects shown (a link to one verdict).
  const asked = /select=([\w-]+)/.exec(location.hash);
  const row = asked && document.querySelector('#verdicts tr[data-action="' + asked[1] + '"]');
  if (row) highlight(row);
  resize();
  document.getElementById('status').hidden = true;
  document.body.dataset.ready = '1';
}
