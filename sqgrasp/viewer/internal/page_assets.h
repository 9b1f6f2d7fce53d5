#pragma once

// Not installed: the fixed parts of the page RenderViewerHtml writes (style
// sheet without the background colour, and scripts). The scene arrives as
// JSON in <script type="application/json" id="sqgrasp-scene">, lengths in mm.

namespace sqgrasp::internal {

inline constexpr char kPageStyle[] = R"css(
html, body { margin: 0; height: 100%; overflow: hidden; }
body { color: #e6e6e6; font: 13px/1.35 system-ui, sans-serif; }
#sqgrasp-canvas { position: absolute; top: 0; left: 0; right: 0; bottom: 0; }
#sqgrasp-legend { position: absolute; top: 8px; left: 8px; max-width: 270px;
  max-height: calc(100% - 32px); overflow: auto; padding: 8px 10px; border-radius: 6px;
  background: rgba(18, 20, 24, 0.85); }
#sqgrasp-legend summary { cursor: pointer; }
#sqgrasp-legend h1 { display: inline; margin: 0; font-size: 15px; overflow-wrap: anywhere; }
#sqgrasp-legend table { border-collapse: collapse; margin: 6px 0; }
#sqgrasp-legend td { padding: 1px 6px 1px 0; vertical-align: top; }
.sq-meta, .sq-hint { color: #a4a9b4; font-size: 12px; }
.sq-hint { margin-top: 6px; font-size: 11px; }
.sq-reason { color: #f0b070; overflow-wrap: anywhere; }
.sq-swatch { display: inline-block; width: 12px; height: 12px; border-radius: 2px;
  vertical-align: -2px; border: 1px solid rgba(255, 255, 255, 0.35); }
.sq-ramp { height: 10px; margin: 3px 0 1px; border-radius: 2px; }
.sq-ramp-labels { display: flex; justify-content: space-between; color: #a4a9b4; font-size: 11px; }
.sq-layers label { margin-right: 8px; white-space: nowrap; }
#sqgrasp-status { margin-top: 6px; color: #80868f; font-size: 11px; }
#sqgrasp-status.sq-bad { color: #ff6b6b; font-size: 13px; font-weight: bold; }
#sqgrasp-errors { margin: 2px 0 0; color: #ff6b6b; font-size: 11px; white-space: pre-wrap; }
#sqgrasp-errors:empty { display: none; }
#sqgrasp-message { position: absolute; top: 40%; left: 50%; transform: translate(-50%, -50%);
  max-width: 460px; padding: 16px 20px; border-radius: 8px; background: #4a1f1f; color: #ffe0e0;
  font-size: 15px; }
#sqgrasp-message[hidden] { display: none; }
)css";

// First script of the page: every later error (three.js failing to load
// included) lands in the status that headless tests read.
inline constexpr char kStatusScript[] = R"js(
window.sqgraspErrors = [];
window.sqgraspSetStatus = function (text) {
  document.body.dataset.status = text;
  var status = document.getElementById('sqgrasp-status');
  if (status) {
    status.textContent = text;
    status.className = text.indexOf('error') === 0 ? 'sq-bad' : '';
  }
};
window.sqgraspReportError = function (message) {
  window.sqgraspErrors.push(String(message));
  var list = document.getElementById('sqgrasp-errors');
  if (list) list.textContent = window.sqgraspErrors.join('\n');
  window.sqgraspSetStatus('error: ' + window.sqgraspErrors[0]);
};
window.onerror = function (message, source, line) {
  window.sqgraspReportError(String(message) + (line ? ' (line ' + line + ')' : ''));
  return false;
};
window.addEventListener('unhandledrejection', function (event) {
  var reason = event.reason;
  window.sqgraspReportError('unhandled rejection: ' + (reason && reason.message ? reason.message : reason));
});
(function () {
  var original = console.error;
  console.error = function () {
    var parts = [];
    for (var i = 0; i < arguments.length; ++i) parts.push(String(arguments[i]));
    window.sqgraspReportError('console.error: ' + parts.join(' '));
    return original.apply(console, arguments);
  };
})();
)js";

inline constexpr char kViewerScript[] = R"js(
(function () {
  'use strict';
  var kMetresPerMm = 0.001;

  function webglAvailable() {
    try {
      var canvas = document.createElement('canvas');
      return !!(window.WebGLRenderingContext &&
                (canvas.getContext('webgl') || canvas.getContext('experimental-webgl')));
    } catch (e) {
      return false;
    }
  }

  function showNoWebgl() {
    var box = document.getElementById('sqgrasp-message');
    box.textContent = 'This 3-D view needs WebGL, which this browser does not provide. ' +
        'Turn on hardware acceleration (or WebGL) in the browser settings, or open the page ' +
        'in another browser.';
    box.hidden = false;
    window.sqgraspSetStatus('error: no WebGL');
  }

  function toVector(mm) {
    return new THREE.Vector3(mm[0], mm[1], mm[2]).multiplyScalar(kMetresPerMm);
  }

  function toQuaternion(wxyz) {
    return new THREE.Quaternion(wxyz[1], wxyz[2], wxyz[3], wxyz[0]).normalize();
  }

  function toMetres(mm) {
    var out = new Float32Array(mm.length);
    for (var i = 0; i < mm.length; ++i) out[i] = mm[i] * kMetresPerMm;
    return out;
  }

  // Spacing of the table and object points (of all without labels), metres,
  // as if they covered the two largest sides of their bounding box evenly.
  function pointSpacing(points_mm, labels) {
    var box = new THREE.Box3();
    var p = new THREE.Vector3();
    var count = 0;
    for (var i = 0; 3 * i < points_mm.length; ++i) {
      if (labels.length && labels[i] === 0) continue;
      box.expandByPoint(p.set(points_mm[3 * i], points_mm[3 * i + 1], points_mm[3 * i + 2]));
      ++count;
    }
    if (count === 0) return 0.002;
    var size = box.getSize(new THREE.Vector3()).multiplyScalar(kMetresPerMm).toArray();
    size.sort(function (a, b) { return b - a; });
    return Math.min(Math.max(Math.sqrt(size[0] * size[1] / count), 0.0005), 0.008);
  }

  // A white disc on a transparent square: round points.
  function roundSprite() {
    var canvas = document.createElement('canvas');
    canvas.width = canvas.height = 64;
    var context = canvas.getContext('2d');
    context.fillStyle = '#ffffff';
    context.beginPath();
    context.arc(32, 32, 30, 0, 2 * Math.PI);
    context.fill();
    return new THREE.CanvasTexture(canvas);
  }

  function addCloud(data, layer) {
    var n = data.points_mm.length / 3;
    if (n === 0) return null;
    var palette = data.colors.palette.map(function (hex) { return new THREE.Color(hex); });
    var fixed = {
      0: new THREE.Color(data.colors.background_points),
      1: new THREE.Color(data.colors.table_points)
    };
    data.objects.forEach(function (object) { fixed[object.id] = new THREE.Color(object.color); });
    var unlabelled = new THREE.Color(data.colors.unlabelled_points);
    var labels = data.labels;
    var colors = new Float32Array(3 * n);
    for (var i = 0; i < n; ++i) {
      var color = unlabelled;
      if (labels.length) {
        var label = labels[i];
        color = fixed[label] ||
                palette[((label - data.first_object_label) % palette.length + palette.length) %
                        palette.length];
      }
      colors[3 * i] = color.r;
      colors[3 * i + 1] = color.g;
      colors[3 * i + 2] = color.b;
    }
    var geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(toMetres(data.points_mm), 3));
    geometry.setAttribute('color', new THREE.BufferAttribute(colors, 3));
    var material = new THREE.PointsMaterial({
      size: pointSpacing(data.points_mm, labels),
      map: roundSprite(),
      alphaTest: 0.5,
      vertexColors: THREE.VertexColors,
      sizeAttenuation: true
    });
    layer.add(new THREE.Points(geometry, material));
    return material;
  }

  function addTable(data, layer) {
    var hull = data.table_hull_mm;
    if (hull.length < 9) return;
    var corners = [];
    for (var i = 0; i + 2 < hull.length; i += 3) corners.push(toVector(hull.slice(i, i + 3)));
    var color = new THREE.Color(data.colors.hull);
    layer.add(new THREE.LineLoop(new THREE.BufferGeometry().setFromPoints(corners),
                                 new THREE.LineBasicMaterial({color: color})));
    // Fill: triangulate the polygon in 2-D coordinates on its plane.
    var normal = data.table ? new THREE.Vector3().fromArray(data.table.normal)
                            : new THREE.Vector3();
    if (!data.table) {  // Newell's normal of the polygon
      for (i = 0; i < corners.length; ++i) {
        var a = corners[i], b = corners[(i + 1) % corners.length];
        normal.x += (a.y - b.y) * (a.z + b.z);
        normal.y += (a.z - b.z) * (a.x + b.x);
        normal.z += (a.x - b.x) * (a.y + b.y);
      }
    }
    if (normal.lengthSq() < 1e-20) return;
    normal.normalize();
    var u = Math.abs(normal.x) < 0.9 ? new THREE.Vector3(1, 0, 0) : new THREE.Vector3(0, 1, 0);
    u.addScaledVector(normal, -u.dot(normal)).normalize();
    var v = new THREE.Vector3().crossVectors(normal, u);
    var contour = corners.map(function (p) { return new THREE.Vector2(p.dot(u), p.dot(v)); });
    var index = [];
    THREE.ShapeUtils.triangulateShape(contour, []).forEach(function (face) {
      index.push(face[0], face[1], face[2]);
    });
    if (index.length === 0) return;
    var fill = new THREE.BufferGeometry().setFromPoints(corners);
    fill.setIndex(index);
    layer.add(new THREE.Mesh(fill, new THREE.MeshBasicMaterial({
      color: color, transparent: true, opacity: 0.12, side: THREE.DoubleSide, depthWrite: false
    })));
  }

  function addSuperquadrics(data, layer) {
    var count = 0;
    data.objects.forEach(function (object) {
      if (!object.mesh) return;
      var geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position',
                            new THREE.BufferAttribute(toMetres(object.mesh.vertices_mm), 3));
      geometry.setIndex(object.mesh.triangles);
      geometry.computeVertexNormals();
      var mesh = new THREE.Mesh(geometry, new THREE.MeshPhongMaterial({
        color: new THREE.Color(object.color), transparent: true, opacity: 0.45,
        depthWrite: false, shininess: 30
      }));
      mesh.renderOrder = 1;
      layer.add(mesh);
      ++count;
    });
    return count;
  }

  function addGrasps(data, layer) {
    data.grasps.forEach(function (grasp) {
      var group = new THREE.Group();
      var color = new THREE.Color(grasp.color);
      var material = new THREE.MeshPhongMaterial({
        color: color,
        transparent: !grasp.best,
        opacity: grasp.best ? 1.0 : 0.55,
        depthWrite: grasp.best,
        emissive: grasp.best ? color.clone().multiplyScalar(0.3) : new THREE.Color(0x000000)
      });
      grasp.bodies.forEach(function (body) {
        var h = body.half_extents_mm;
        var geometry = new THREE.BoxBufferGeometry(2 * h[0] * kMetresPerMm, 2 * h[1] * kMetresPerMm,
                                                   2 * h[2] * kMetresPerMm);
        var position = toVector(body.center_mm);
        var orientation = toQuaternion(body.orientation_wxyz);
        var box = new THREE.Mesh(geometry, material);
        box.position.copy(position);
        box.quaternion.copy(orientation);
        box.renderOrder = 2;
        group.add(box);
        if (grasp.best) {  // white outline
          var edges = new THREE.LineSegments(new THREE.EdgesGeometry(geometry),
                                             new THREE.LineBasicMaterial({color: 0xffffff}));
          edges.position.copy(position);
          edges.quaternion.copy(orientation);
          group.add(edges);
        }
      });
      var tcp = toVector(grasp.position_mm);
      var pregrasp = toVector(grasp.pregrasp_mm);
      var direction = new THREE.Vector3().subVectors(tcp, pregrasp);
      var length = direction.length();
      if (length > 1e-6) {
        var head = Math.min(0.3 * length, 0.015);
        group.add(new THREE.ArrowHelper(direction.divideScalar(length), pregrasp, length,
                                        grasp.best ? 0xffffff : color.getHex(), head, 0.5 * head));
      }
      if (grasp.best) {
        var axes = new THREE.AxesHelper(0.03);
        axes.position.copy(tcp);
        axes.quaternion.copy(toQuaternion(grasp.orientation_wxyz));
        group.add(axes);
      }
      layer.add(group);
    });
  }

  function run() {
    if (typeof THREE === 'undefined') throw new Error('three.js did not load');
    if (typeof THREE.OrbitControls !== 'function') throw new Error('OrbitControls did not load');
    var data = JSON.parse(document.getElementById('sqgrasp-scene').textContent);
    if (!webglAvailable()) {
      showNoWebgl();
      return;
    }
    var renderer;
    try {
      renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
    } catch (e) {
      showNoWebgl();
      return;
    }
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(window.innerWidth, window.innerHeight);
    renderer.setClearColor(new THREE.Color(data.colors.background), 1);
    document.getElementById('sqgrasp-canvas').appendChild(renderer.domElement);

    var scene = new THREE.Scene();
    var layers = {};
    ['cloud', 'table', 'superquadrics', 'grasps'].forEach(function (name) {
      layers[name] = new THREE.Group();
      layers[name].name = name;
      scene.add(layers[name]);
    });
    var pointsMaterial = addCloud(data, layers.cloud);
    addTable(data, layers.table);
    var numSuperquadrics = addSuperquadrics(data, layers.superquadrics);
    addGrasps(data, layers.grasps);

    // The sensor's view of the objects' centre; near and far from the scene's extent.
    var view = data.view;
    var target = toVector(view.target_mm);
    var camera = new THREE.PerspectiveCamera(
        50, window.innerWidth / Math.max(1, window.innerHeight), 0.001, 100);
    camera.up.fromArray(view.up);
    camera.position.copy(toVector(view.camera_mm));
    camera.lookAt(target);
    var sphere = new THREE.Box3().setFromObject(scene).getBoundingSphere(new THREE.Sphere());
    var reach = camera.position.distanceTo(sphere.center) + Math.max(sphere.radius, 0.1);
    camera.near = Math.max(1e-4, 1e-3 * reach);
    camera.far = 20 * reach;
    camera.updateProjectionMatrix();

    scene.add(new THREE.AmbientLight(0xffffff, 0.55));
    var headlight = new THREE.DirectionalLight(0xffffff, 0.65);  // follows the camera
    headlight.position.set(0.2, 0.4, 0);
    headlight.target.position.set(0, 0, -1);
    camera.add(headlight);
    camera.add(headlight.target);
    scene.add(camera);

    // OrbitControls takes camera.up when it is built.
    var controls = new THREE.OrbitControls(camera, renderer.domElement);
    controls.target.copy(target);
    controls.screenSpacePanning = true;
    controls.maxDistance = 10 * reach;
    controls.update();
    controls.saveState();

    var pending = false;
    function render() {
      pending = false;
      renderer.render(scene, camera);
    }
    function requestRender() {
      if (!pending) {
        pending = true;
        window.requestAnimationFrame(render);
      }
    }
    controls.addEventListener('change', requestRender);
    window.addEventListener('resize', function () {
      camera.aspect = window.innerWidth / Math.max(1, window.innerHeight);
      camera.updateProjectionMatrix();
      renderer.setSize(window.innerWidth, window.innerHeight);
      requestRender();
    });
    window.addEventListener('keydown', function (event) {
      if (pointsMaterial && (event.key === '+' || event.key === '=')) {
        pointsMaterial.size *= 1.25;
      } else if (pointsMaterial && event.key === '-') {
        pointsMaterial.size /= 1.25;
      } else if (event.key === 'r') {
        controls.reset();
      } else {
        return;
      }
      requestRender();
    });
    Object.keys(layers).forEach(function (name) {
      var box = document.getElementById('sqgrasp-layer-' + name);
      if (!box) return;
      box.addEventListener('change', function () {
        layers[name].visible = box.checked;
        requestRender();
      });
    });

    render();
    var gl = renderer.getContext();
    if (gl.isContextLost && gl.isContextLost()) throw new Error('the WebGL context was lost');
    document.body.dataset.drawnPoints = String(data.points_mm.length / 3);
    document.body.dataset.drawnSuperquadrics = String(numSuperquadrics);
    document.body.dataset.drawnGrasps = String(data.grasps.length);
    window.sqgraspViewer = {scene: scene, camera: camera, controls: controls, render: requestRender};
    if (window.sqgraspErrors.length === 0) window.sqgraspSetStatus('ready');
  }

  try {
    run();
  } catch (e) {
    window.sqgraspReportError(e && e.message ? e.message : String(e));
  }
})();
)js";

}  // namespace sqgrasp::internal
