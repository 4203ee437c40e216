// The report page's behaviour: the legend of the 2D previews and the 3D room viewer.
//
// A classic script, because the page is opened from file://: vendor/three.min.js and
// vendor/OrbitControls.js are loaded before it (global THREE). Scene data arrives through
// hlScene() calls made by scenes/STEM.js scripts, which the viewer inserts on demand.
//
// Page contract (coordinator/index_html.cc writes it):
//   figure[data-scene="scenes/STEM.js"][data-room] ... button.view3d   one per laid-out room
//   #legend                                                            filled here
//   #viewer[hidden]                                                    the 3D view is built inside
//   URL hash #3d=STEM                                                  opens that scene on load
// Once the viewer has drawn a scene, window.hlViewerReady is true and body[data-viewer] is
// "ready"; when it cannot draw one, body[data-viewer] is "error" and #viewer shows why.
(function () {
  'use strict';

  // ---------------------------------------------------------------------------------------------
  // Colours of the 2D previews, as core/render/svg.cc RenderSvg() draws them.

  const PREVIEW = {
    floorFill: '#f7f4ee',      // polygon.room fill
    floorStroke: '#333333',    // polygon.room stroke (3 px)
    door: '#c0392b',           // rect.door, and the dashed outline of a door's clearance
    window: '#2980b9',         // rect.window, and the dashed outline of a window's clearance
    hatch: '#c0392b',          // pattern#hatch: 45° red lines at opacity 0.5, for both kinds
    objectStroke: '#222222',   // object outline and the centre-to-front line
    floorOpacity: 0.6,         // fill-opacity of objects standing on the floor
    raisedOpacity: 0.9,        // fill-opacity of objects whose base is above 0.05 m
  };

  // "#rrggbb" of HSV with h in degrees, s and v in [0, 1]; svg.cc Hsv().
  function hsvColour(h, s, v) {
    const c = v * s;
    const hp = (h % 360) / 60;
    const x = c * (1 - Math.abs((hp % 2) - 1));
    const rgb = hp < 1 ? [c, x, 0] : hp < 2 ? [x, c, 0] : hp < 3 ? [0, c, x]
      : hp < 4 ? [0, x, c] : hp < 5 ? [x, 0, c] : [c, 0, x];
    const m = v - c;
    return '#' + rgb.map((u) => Math.round((u + m) * 255).toString(16).padStart(2, '0')).join('');
  }

  // A group's colour in the previews: svg.cc GroupColour(), golden-angle hues. Group ids below 0
  // (no group) get group 0's colour there.
  function previewGroupColour(group) {
    return hsvColour((37 + 137.508 * Math.max(group, 0)) % 360, 0.55, 0.85);
  }

  // A group's colour in the 3D view: the preview's hue for groups 0, 1, ...; grey for no group.
  const UNGROUPED_3D = '#9a9a9a';
  function viewerGroupColour(group) {
    return group < 0 ? UNGROUPED_3D : previewGroupColour(group);
  }

  // ---------------------------------------------------------------------------------------------
  // The legend: small SVG swatches drawn with the previews' own colours and patterns.

  const SWATCH = 'width="30" height="18" viewBox="0 0 30 18"';

  function hatchSwatch(id, outline) {
    return `<svg ${SWATCH}><defs><pattern id="${id}" width="8" height="8"
      patternUnits="userSpaceOnUse" patternTransform="rotate(45)"><line x1="0" y1="0" x2="0"
      y2="8" stroke="${PREVIEW.hatch}" stroke-width="2" opacity="0.5"/></pattern></defs>
      <rect x="1" y="1" width="28" height="16" fill="url(#${id})" stroke="${outline}"
      stroke-dasharray="4 3"/></svg>`;
  }

  function objectSwatch(colour, opacity) {
    return `<svg ${SWATCH}><rect x="2" y="2" width="26" height="14" fill="${colour}"
      fill-opacity="${opacity}" stroke="${PREVIEW.objectStroke}"/><line x1="15" y1="9" x2="15"
      y2="2" stroke="${PREVIEW.objectStroke}"/></svg>`;
  }

  function groupStrip(count) {
    let cells = '';
    for (let g = 0; g < count; ++g) {
      cells += `<rect x="${g * 12}" y="1" width="12" height="16" fill="${previewGroupColour(g)}"
        fill-opacity="${PREVIEW.floorOpacity}" stroke="${PREVIEW.objectStroke}"/>`;
    }
    return `<svg width="${count * 12}" height="18" viewBox="0 0 ${count * 12} 18">${cells}</svg>`;
  }

  function legendEntry(swatch, text) {
    return `<span class="legend-entry">${swatch}<span>${text}</span></span>`;
  }

  function fillLegend(box) {
    const rect = (fill, stroke) => `<svg ${SWATCH}><rect x="1" y="1" width="28" height="16"
      fill="${fill}" stroke="${stroke || 'none'}" ${stroke ? 'stroke-width="2"' : ''}/></svg>`;
    box.innerHTML = '<p class="legend-title">Preview legend (plan: x to the right, z upwards)</p>' +
      legendEntry(rect(PREVIEW.floorFill, PREVIEW.floorStroke), 'room floor and walls') +
      legendEntry(rect(PREVIEW.door), 'door') +
      legendEntry(rect(PREVIEW.window), 'window') +
      legendEntry(hatchSwatch('hl-legend-hatch-door', PREVIEW.door), 'door clearance, kept free') +
      legendEntry(hatchSwatch('hl-legend-hatch-window', PREVIEW.window),
        'window clearance, kept free') +
      legendEntry(groupStrip(8), 'coherent groups 0, 1, 2, … (one colour each; objects in ' +
        'no group share group 0’s colour)') +
      legendEntry(objectSwatch(previewGroupColour(0), PREVIEW.floorOpacity),
        'object on the floor; the line points to its front') +
      legendEntry(objectSwatch(previewGroupColour(0), PREVIEW.raisedOpacity),
        'object on a surface or a wall (more opaque)') +
      '<p class="legend-note">Labels name each object; objects that could not be placed are ' +
      'listed under the plan. The 3D view uses the same group colours, with objects in no group ' +
      'in grey.</p>';
  }

  // ---------------------------------------------------------------------------------------------
  // Scene data: checks and geometry helpers over plain arrays ([x, z] floor points, world boxes).

  // A problem with `data` from a scene script as text, or '' when it can be drawn.
  function sceneProblem(data) {
    if (!data || typeof data !== 'object') return 'no scene object';
    if (!Array.isArray(data.floor) || data.floor.length < 3) return 'floor: fewer than 3 points';
    if (!(data.height > 0)) return 'height: not a positive number';
    for (const key of ['openings', 'after']) {
      if (!Array.isArray(data[key])) return `${key}: not a list`;
    }
    if (data.before != null && !Array.isArray(data.before)) return 'before: not a list';
    return '';
  }

  // Twice the signed area of floor polygon `floor` in the (x, z) plane; > 0 when counter-clockwise.
  function doubleArea(floor) {
    let sum = 0;
    floor.forEach(([x, z], i) => {
      const [nx, nz] = floor[(i + 1) % floor.length];
      sum += x * nz - nx * z;
    });
    return sum;
  }

  function floorBounds(floor) {
    const xs = floor.map((p) => p[0]);
    const zs = floor.map((p) => p[1]);
    return {minX: Math.min(...xs), maxX: Math.max(...xs), minZ: Math.min(...zs),
      maxZ: Math.max(...zs)};
  }

  // Edge i of the floor, from vertex i to i + 1: start point, unit direction, length [m], whether
  // the room lies to the left of the direction ((-uz, ux) points inwards), and no holes yet.
  function floorEdges(floor) {
    const inwardSign = doubleArea(floor) > 0 ? 1 : -1;
    return floor.map(([ax, az], i) => {
      const [bx, bz] = floor[(i + 1) % floor.length];
      const length = Math.hypot(bx - ax, bz - az) || 1e-9;
      const ux = (bx - ax) / length;
      const uz = (bz - az) / length;
      return {ax, az, ux, uz, length, roomOnLeft: inwardSign > 0, holes: []};
    });
  }

  function distanceToEdge(e, x, z) {
    const s = Math.min(Math.max((x - e.ax) * e.ux + (z - e.az) * e.uz, 0), e.length);
    return Math.hypot(e.ax + e.ux * s - x, e.az + e.uz * s - z);
  }

  // Gives each opening to the edge nearest its box centre as a hole: the span [s0, s1] of the
  // box's footprint projected on the edge [m from the edge start] and heights [y0, y1] [m]. Doors
  // open from the floor up to their top; windows between their bottom and top.
  function cutOpenings(edges, openings, height) {
    for (const o of openings) {
      const cx = (o.min[0] + o.max[0]) / 2;
      const cz = (o.min[2] + o.max[2]) / 2;
      let edge = edges[0];
      for (const e of edges) {
        if (distanceToEdge(e, cx, cz) < distanceToEdge(edge, cx, cz)) edge = e;
      }
      const along = [[o.min[0], o.min[2]], [o.max[0], o.min[2]], [o.min[0], o.max[2]],
        [o.max[0], o.max[2]]].map(([x, z]) => (x - edge.ax) * edge.ux + (z - edge.az) * edge.uz);
      const s0 = Math.max(Math.min(...along), 0);
      const s1 = Math.min(Math.max(...along), edge.length);
      const y0 = o.kind === 'door' ? 0 : Math.max(o.min[1], 0);
      const y1 = Math.min(o.max[1], height);
      if (s1 > s0 && y1 > y0) edge.holes.push({s0, s1, y0, y1, kind: o.kind});
    }
  }

  // The solid parts of `edge`'s wall as rectangles {s0, s1, y0, y1}: the span is split at every
  // hole's ends, and each piece keeps the heights in [0, height] no hole of it covers.
  function wallPieces(edge, height) {
    const cuts = [0, edge.length];
    for (const h of edge.holes) cuts.push(h.s0, h.s1);
    cuts.sort((a, b) => a - b);
    const pieces = [];
    for (let i = 0; i + 1 < cuts.length; ++i) {
      const s0 = cuts[i];
      const s1 = cuts[i + 1];
      if (s1 - s0 < 1e-6) continue;
      const mid = (s0 + s1) / 2;
      const gaps = edge.holes.filter((h) => h.s0 <= mid && mid <= h.s1)
        .sort((a, b) => a.y0 - b.y0);
      let y = 0;
      for (const g of gaps) {
        if (g.y0 > y) pieces.push({s0, s1, y0: y, y1: g.y0});
        y = Math.max(y, g.y1);
      }
      if (height > y) pieces.push({s0, s1, y0: y, y1: height});
    }
    return pieces;
  }

  // Appends to `out` the two triangles of rectangle `r` on `edge`'s line, wound so that their
  // front faces look into the room.
  function pushWallQuad(out, edge, r) {
    const at = (s, y) => [edge.ax + edge.ux * s, y, edge.az + edge.uz * s];
    const a = at(r.s0, r.y0);
    const b = at(r.s1, r.y0);
    const c = at(r.s1, r.y1);
    const d = at(r.s0, r.y1);
    // (b - a) x (c - a) is the edge's left normal, so a, b, c faces left.
    for (const v of edge.roomOnLeft ? [a, b, c, a, c, d] : [a, c, b, a, d, c]) out.push(...v);
  }

  // ---------------------------------------------------------------------------------------------
  // Three.js objects for one room. Every function returns new objects the caller owns.

  function floorMesh(floor) {
    const shape = new THREE.Shape(floor.map(([x, z]) => new THREE.Vector2(x, -z)));
    const mesh = new THREE.Mesh(new THREE.ShapeBufferGeometry(shape),
      new THREE.MeshLambertMaterial({color: PREVIEW.floorFill, side: THREE.DoubleSide,
        polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1}));
    mesh.rotation.x = -Math.PI / 2;  // shape (x, -z) -> world (x, 0, z)
    return mesh;
  }

  function quadsMesh(positions, material) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
    geometry.computeVertexNormals();
    return new THREE.Mesh(geometry, material);
  }

  // The walls' inner faces, one-sided: a wall between the camera and the room is not drawn, so
  // the room stays visible from every side. Outlines mark the walls' tops and corners.
  function wallObjects(edges, height) {
    const positions = [];
    for (const e of edges) {
      for (const piece of wallPieces(e, height)) pushWallQuad(positions, e, piece);
    }
    const walls = quadsMesh(positions, new THREE.MeshLambertMaterial({color: '#ddd8cf'}));
    const lines = [];
    for (const e of edges) {
      const [bx, bz] = [e.ax + e.ux * e.length, e.az + e.uz * e.length];
      lines.push(e.ax, height, e.az, bx, height, bz, e.ax, 0, e.az, e.ax, height, e.az,
        e.ax, 0.002, e.az, bx, 0.002, bz);
    }
    const outline = lineSegments(lines, PREVIEW.floorStroke);
    return [walls, outline];
  }

  function lineSegments(positions, colour) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
    return new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({color: colour}));
  }

  // Each opening's box as an outline in the preview's door or window colour; windows also get a
  // translucent pane in their hole.
  function openingObjects(openings, edges) {
    const result = [];
    for (const o of openings) {
      const size = [0, 1, 2].map((k) => Math.max(o.max[k] - o.min[k], 0.02));
      const box = new THREE.BoxBufferGeometry(size[0], size[1], size[2]);
      const frame = new THREE.LineSegments(new THREE.EdgesGeometry(box),
        new THREE.LineBasicMaterial({color: o.kind === 'door' ? PREVIEW.door : PREVIEW.window}));
      box.dispose();
      frame.position.set(...[0, 1, 2].map((k) => (o.min[k] + o.max[k]) / 2));
      result.push(frame);
    }
    const panes = [];
    for (const e of edges) {
      for (const h of e.holes) if (h.kind === 'window') pushWallQuad(panes, e, h);
    }
    if (panes.length) {
      result.push(quadsMesh(panes, new THREE.MeshBasicMaterial({color: PREVIEW.window,
        transparent: true, opacity: 0.25, side: THREE.DoubleSide, depthWrite: false})));
    }
    return result;
  }

  // The placed objects of one pose as boxes in their group's colour, with dark edges and a line
  // on the top face from the centre to the front (local +z), as in the previews.
  function furnitureGroup(objects, materials) {
    const group = new THREE.Group();
    const edgeMaterial = materials.get('edges');
    for (const o of objects) {
      if (!o.placed) continue;
      if (!materials.has(o.group)) {
        materials.set(o.group, new THREE.MeshLambertMaterial({color: viewerGroupColour(o.group)}));
      }
      const [sx, sy, sz] = o.size.map((v) => Math.max(v, 0.01));
      const geometry = new THREE.BoxBufferGeometry(sx, sy, sz);
      const box = new THREE.Mesh(geometry, materials.get(o.group));
      box.add(new THREE.LineSegments(new THREE.EdgesGeometry(geometry), edgeMaterial));
      const top = sy / 2 + 0.003;
      const front = new THREE.BufferGeometry();
      front.setAttribute('position', new THREE.Float32BufferAttribute([0, top, 0, 0, top, sz / 2],
        3));
      box.add(new THREE.LineSegments(front, edgeMaterial));
      box.position.set(o.center[0], o.center[1], o.center[2]);
      box.rotation.y = o.theta || 0;
      box.userData.object = o;
      group.add(box);
    }
    return group;
  }

  function disposeTree(root) {
    const materials = new Set();
    root.traverse((node) => {
      if (node.geometry) node.geometry.dispose();
      if (node.material) materials.add(node.material);
    });
    materials.forEach((m) => m.dispose());
  }

  // ---------------------------------------------------------------------------------------------
  // Labels: HTML overlays at the top of each placed box, placed again after every frame. Bigger
  // footprints go first; a label that would overlap one already shown, or falls outside the view,
  // is hidden. Zooming in spreads the boxes apart and brings the hidden labels back, so crowded
  // and large rooms stay readable.

  function makeLabels(layer, objects) {
    const labels = objects.filter((o) => o.placed).map((o) => {
      const div = document.createElement('div');
      div.className = 'viewer-label';
      div.textContent = o.category || o.model || o.id;
      div.title = `${o.id} · ${o.model}${o.group >= 0 ? ' · group ' + o.group : ''}`;
      layer.appendChild(div);
      const anchor = new THREE.Vector3(o.center[0], o.center[1] + o.size[1] / 2, o.center[2]);
      return {div, anchor, priority: o.size[0] * o.size[2], width: 0, height: 0};
    });
    labels.sort((a, b) => b.priority - a.priority);
    for (const l of labels) {
      l.width = l.div.offsetWidth;
      l.height = l.div.offsetHeight;
    }
    return labels;
  }

  function placeLabels(labels, camera, width, height, shown) {
    const taken = [];
    const p = new THREE.Vector3();
    for (const l of labels) {
      p.copy(l.anchor).project(camera);
      const x = Math.round((p.x + 1) / 2 * width - l.width / 2);
      const y = Math.round((1 - p.y) / 2 * height - l.height - 3);
      const rect = {x0: x - 2, y0: y - 1, x1: x + l.width + 2, y1: y + l.height + 1};
      const visible = shown && p.z > -1 && p.z < 1 && rect.x0 >= 0 && rect.y0 >= 0 &&
        rect.x1 <= width && rect.y1 <= height &&
        !taken.some((t) => rect.x0 < t.x1 && t.x0 < rect.x1 && rect.y0 < t.y1 && t.y0 < rect.y1);
      l.div.style.visibility = visible ? 'visible' : 'hidden';
      if (!visible) continue;
      taken.push(rect);
      l.div.style.transform = `translate(${x}px, ${y}px)`;
    }
  }

  // ---------------------------------------------------------------------------------------------
  // The viewer: one WebGL renderer, made on first use and kept; one room at a time.

  const POSES = ['after', 'before'];

  class RoomViewer {
    constructor(box) {
      this.box_ = box;
      this.scenes_ = new Map();  // stem -> scene data from hlScene()
      this.requested_ = '';      // stem the viewer shows or waits for ('' when closed)
      this.opener_ = null;       // element that gets the focus back on close
      this.gl_ = null;           // {renderer, scene, camera, controls}, or null before first use
      this.room_ = null;         // {stem, data, root, poses: {after, before}, labels}
      this.pose_ = 'after';
      this.labelsShown_ = true;
      this.framePending_ = false;
      this.buildDom_();
    }

    buildDom_() {
      this.box_.innerHTML = `<div class="viewer-panel" role="dialog" aria-label="3D view">
        <div class="viewer-bar"><span class="viewer-title"></span>
        <span class="viewer-caption"></span><span class="viewer-tools">
        <span class="viewer-poses" hidden><button type="button" data-pose="after">after</button
          ><button type="button" data-pose="before">before</button></span>
        <label><input type="checkbox" class="viewer-show-labels" checked> labels</label>
        <button type="button" class="viewer-close" aria-label="Close the 3D view">✕</button>
        </span></div>
        <div class="viewer-body"><div class="viewer-stage"><div class="viewer-labels"></div>
        <div class="viewer-message" hidden></div></div>
        <div class="viewer-side"></div></div></div>`;
      const find = (selector) => this.box_.querySelector(selector);
      this.title_ = find('.viewer-title');
      this.caption_ = find('.viewer-caption');
      this.poseButtons_ = find('.viewer-poses');
      this.stage_ = find('.viewer-stage');
      this.labelLayer_ = find('.viewer-labels');
      this.message_ = find('.viewer-message');
      this.side_ = find('.viewer-side');
      this.poseButtons_.addEventListener('click', (e) => {
        const pose = e.target.dataset.pose;
        if (pose && this.room_ && this.room_.poses[pose]) {
          this.setPose_(pose);
          this.drawFrame_();
        }
      });
      find('.viewer-show-labels').addEventListener('change', (e) => {
        this.labelsShown_ = e.target.checked;
        this.requestFrame_();
      });
      find('.viewer-close').addEventListener('click', () => this.close());
      this.box_.addEventListener('click', (e) => {
        if (e.target === this.box_) this.close();  // a click on the backdrop
      });
    }

    // Opens the scene of figure `figure` (one with data-scene), loading its script when needed.
    open(figure, opener) {
      const stem = sceneStem(figure);
      this.opener_ = opener || null;
      this.requested_ = stem;
      this.describe_(figure.dataset.room || stem, '');
      this.box_.hidden = false;
      document.body.dataset.viewer = 'loading';
      if (this.scenes_.has(stem)) {
        this.show_(stem);
        return;
      }
      this.showMessage_(`Loading ${figure.dataset.room || stem}…`, 'loading');
      const script = document.createElement('script');
      script.src = figure.dataset.scene;
      script.dataset.stem = stem;
      script.onerror = () => {
        script.remove();
        if (this.requested_ === stem) this.showMessage_(`Could not load ${figure.dataset.scene}.`);
      };
      document.head.appendChild(script);
    }

    // Takes the data of scene `stem` (from hlScene) and shows it if it is the one requested.
    receive(stem, data) {
      this.scenes_.set(stem, data);
      if (stem === this.requested_) this.show_(stem);
    }

    // Opens with a message instead of a scene: `text` says why nothing is drawn.
    fail(text) {
      this.requested_ = '';
      this.describe_('3D view', '');
      this.box_.hidden = false;
      this.showMessage_(text);
    }

    close() {
      if (this.box_.hidden) return;
      this.box_.hidden = true;
      this.requested_ = '';
      forgetHash();
      if (this.opener_) this.opener_.focus();
    }

    // Sets the bar's title and caption and empties the side text and the pose buttons.
    describe_(title, caption) {
      this.title_.textContent = title;
      this.caption_.textContent = caption;
      this.side_.textContent = '';
      this.poseButtons_.hidden = true;
    }

    isOpen() {
      return !this.box_.hidden;
    }

    // Whether scene `stem` is shown or being loaded.
    wants(stem) {
      return this.isOpen() && this.requested_ === stem;
    }

    showMessage_(text, state = 'error') {
      this.message_.textContent = text;
      this.message_.hidden = false;
      if (this.gl_) this.gl_.renderer.domElement.hidden = true;
      this.labelLayer_.hidden = true;
      document.body.dataset.viewer = state;
    }

    show_(stem) {
      const data = this.scenes_.get(stem);
      const problem = sceneProblem(data);
      if (problem) {
        this.showMessage_(`scenes/${stem}.js cannot be drawn: ${problem}.`);
        return;
      }
      if (!this.gl_) this.gl_ = createGl(this.stage_, () => this.requestFrame_());
      if (!this.gl_) {
        this.showMessage_('The 3D view needs WebGL, which this browser does not offer here ' +
          '(it may be switched off, or there is no graphics support). The 2D previews still ' +
          'show every layout.');
        return;
      }
      this.message_.hidden = true;
      this.gl_.renderer.domElement.hidden = false;
      this.labelLayer_.hidden = false;
      this.replaceRoom_(stem, data);
      this.describe_(data.room || stem, '');
      this.poseButtons_.hidden = !this.room_.poses.before;
      this.box_.querySelector('.viewer-close').focus();
      this.setPose_('after');
      this.fitCamera_();
      this.drawFrame_();
    }

    replaceRoom_(stem, data) {
      if (this.room_) {
        this.gl_.scene.remove(this.room_.root);
        disposeTree(this.room_.root);
      }
      const root = new THREE.Group();
      const edges = floorEdges(data.floor);
      cutOpenings(edges, data.openings, data.height);
      root.add(floorMesh(data.floor), ...wallObjects(edges, data.height),
        ...openingObjects(data.openings, edges));
      const materials = new Map([['edges', new THREE.LineBasicMaterial({color: '#333333'})]]);
      const poses = {};
      for (const pose of POSES) {
        if (!data[pose]) continue;
        poses[pose] = furnitureGroup(data[pose], materials);
        root.add(poses[pose]);
      }
      this.gl_.scene.add(root);
      this.labelLayer_.textContent = '';
      const labels = {};
      for (const pose of Object.keys(poses)) {
        labels[pose] = makeLabels(this.labelLayer_, data[pose]);
      }
      this.room_ = {stem, data, root, poses, labels};
    }

    // Makes the furniture of `pose` ('after' or 'before', one the room has) the visible one and
    // describes it beside the view; the next frame draws it.
    setPose_(pose) {
      this.pose_ = pose;
      this.box_.dataset.pose = pose;
      for (const name of Object.keys(this.room_.poses)) {
        this.room_.poses[name].visible = name === pose;
        for (const l of this.room_.labels[name]) l.div.style.visibility = 'hidden';
      }
      for (const b of this.poseButtons_.querySelectorAll('button')) {
        b.setAttribute('aria-pressed', String(b.dataset.pose === pose));
      }
      const data = this.room_.data;
      this.caption_.textContent = sceneCaption(data, data[pose], pose);
      this.side_.textContent = '';
      this.side_.appendChild(describeObjects(data[pose]));
    }

    // Frames the room from the +z side and above: the camera starts where the bounding sphere of
    // floor and walls fits, then moves until the box's corners fill about 90% of the view.
    fitCamera_() {
      const {camera, controls} = this.gl_;
      const b = floorBounds(this.room_.data.floor);
      const height = this.room_.data.height;
      const centre = new THREE.Vector3((b.minX + b.maxX) / 2, height * 0.3, (b.minZ + b.maxZ) / 2);
      const radius = 0.5 * Math.hypot(b.maxX - b.minX, b.maxZ - b.minZ, height);
      this.resize_();
      const vertical = camera.fov * Math.PI / 180;
      const horizontal = 2 * Math.atan(Math.tan(vertical / 2) * camera.aspect);
      let distance = radius / Math.sin(Math.min(vertical, horizontal) / 2);
      const direction = new THREE.Vector3(0.35, 1.0, 0.85).normalize();
      const corners = [];
      for (const x of [b.minX, b.maxX]) {
        for (const y of [0, height]) {
          for (const z of [b.minZ, b.maxZ]) corners.push(new THREE.Vector3(x, y, z));
        }
      }
      const p = new THREE.Vector3();
      for (let i = 0; i < 4; ++i) {
        camera.position.copy(centre).addScaledVector(direction, distance);
        camera.lookAt(centre);
        camera.updateMatrixWorld();
        const extent = Math.max(...corners.map((c) => {
          p.copy(c).project(camera);
          return Math.max(Math.abs(p.x), Math.abs(p.y));
        }));
        distance *= Math.min(Math.max(extent / 0.9, 0.5), 2);
      }
      camera.position.copy(centre).addScaledVector(direction, distance);
      camera.near = distance / 100;
      camera.far = distance * 10;
      camera.updateProjectionMatrix();
      controls.target.copy(centre);
      controls.maxDistance = distance * 4;
      controls.minDistance = Math.min(0.5, distance / 4);
      controls.update();
    }

    resize_() {
      const {renderer, camera} = this.gl_;
      const width = Math.max(this.stage_.clientWidth, 1);
      const height = Math.max(this.stage_.clientHeight, 1);
      renderer.setSize(width, height, false);
      camera.aspect = width / height;
      camera.updateProjectionMatrix();
    }

    requestFrame_() {
      if (this.framePending_ || !this.room_ || !this.isOpen()) return;
      this.framePending_ = true;
      requestAnimationFrame(() => {
        this.framePending_ = false;
        if (this.isOpen()) this.drawFrame_();
      });
    }

    drawFrame_() {
      const {renderer, scene, camera} = this.gl_;
      const width = this.stage_.clientWidth;
      const height = this.stage_.clientHeight;
      renderer.render(scene, camera);
      placeLabels(this.room_.labels[this.pose_], camera, width, height, this.labelsShown_);
      this.gl_.frames += 1;
      window.hlViewerReady = true;
      window.hlViewerFrames = this.gl_.frames;
      document.body.dataset.viewer = 'ready';
    }

    onResize() {
      if (!this.gl_ || !this.room_ || !this.isOpen()) return;
      this.resize_();
      this.drawFrame_();
    }
  }

  // A renderer, scene, camera and orbit controls drawing into a new canvas in `stage`, or null
  // when WebGL is not available. `onChange` is called whenever the camera moves.
  function createGl(stage, onChange) {
    const canvas = document.createElement('canvas');
    const attributes = {antialias: true, preserveDrawingBuffer: true};
    const context = canvas.getContext('webgl', attributes);
    if (!context) return null;
    const renderer = new THREE.WebGLRenderer(Object.assign({canvas, context}, attributes));
    renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    renderer.setClearColor('#e8ecf1');
    stage.insertBefore(canvas, stage.firstChild);
    const scene = new THREE.Scene();
    scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8577, 0.62));
    const sun = new THREE.DirectionalLight(0xffffff, 0.4);
    sun.position.set(0.5, 1, 0.7);
    scene.add(sun);
    const camera = new THREE.PerspectiveCamera(40, 1, 0.05, 100);
    const controls = new THREE.OrbitControls(camera, canvas);
    controls.screenSpacePanning = true;
    controls.maxPolarAngle = Math.PI * 0.49;  // stay above the floor
    controls.addEventListener('change', onChange);
    return {renderer, scene, camera, controls, frames: 0};
  }

  // "file · type · after: 12 placed, 1 not placed · 4 groups · 1 door, 2 windows" for `objects`,
  // the furniture of `pose`.
  function sceneCaption(data, objects, pose) {
    const placed = objects.filter((o) => o.placed).length;
    const groups = new Set(objects.filter((o) => o.placed && o.group >= 0).map((o) => o.group));
    const count = (n, word) => `${n} ${word}${n === 1 ? '' : 's'}`;
    const doors = data.openings.filter((o) => o.kind === 'door').length;
    const parts = [data.file, data.type,
      `${pose}: ${placed} placed` + (placed < objects.length ?
        `, ${objects.length - placed} not placed` : ''),
      count(groups.size, 'group'),
      `${count(doors, 'door')}, ${count(data.openings.length - doors, 'window')}`];
    return parts.filter(Boolean).join(' · ');
  }

  // The side text: each group's colour and categories, then the objects that are not placed.
  function describeObjects(objects) {
    const list = document.createElement('div');
    const byGroup = new Map();
    for (const o of objects.filter((x) => x.placed)) {
      const key = o.group >= 0 ? o.group : -1;
      if (!byGroup.has(key)) byGroup.set(key, []);
      byGroup.get(key).push(o.category || o.model);
    }
    for (const group of [...byGroup.keys()].sort((a, b) => (a < 0) - (b < 0) || a - b)) {
      const row = document.createElement('p');
      const swatch = document.createElement('span');
      swatch.className = 'viewer-swatch';
      swatch.style.background = viewerGroupColour(group);
      row.append(swatch, `${group >= 0 ? 'group ' + group : 'no group'}: ` +
        countedNames(byGroup.get(group)));
      list.appendChild(row);
    }
    const missing = objects.filter((o) => !o.placed);
    if (missing.length) {
      const row = document.createElement('p');
      row.className = 'viewer-unplaced';
      row.textContent = 'not placed: ' +
        missing.map((o) => `${o.id} (${o.category || o.model})`).join(', ');
      list.appendChild(row);
    }
    const hint = document.createElement('p');
    hint.className = 'viewer-hint';
    hint.textContent = 'drag: orbit · right-drag or shift-drag: pan · wheel: zoom · Esc: close';
    list.appendChild(hint);
    return list;
  }

  // "chair ×4, table" from ["chair", "table", "chair", ...], in order of first appearance.
  function countedNames(names) {
    const counts = new Map();
    for (const n of names) counts.set(n, (counts.get(n) || 0) + 1);
    return [...counts].map(([n, c]) => (c > 1 ? `${n} ×${c}` : n)).join(', ');
  }

  // ---------------------------------------------------------------------------------------------
  // The page: figures, the URL hash and the scene scripts' entry point.

  // STEM of a figure whose data-scene is "scenes/STEM.js".
  function sceneStem(figure) {
    const match = /([^/]+)\.js$/.exec(figure.dataset.scene || '');
    return match ? match[1] : '';
  }

  // The figure whose scene is `stem`, or null. Only the page's own figures name scene scripts, so
  // the hash cannot make the page load any other script.
  function figureOfStem(stem) {
    for (const f of document.querySelectorAll('figure[data-scene]')) {
      if (sceneStem(f) === stem) return f;
    }
    return null;
  }

  function hashStem() {
    const match = /^#3d=(.+)$/.exec(window.location.hash);
    if (!match) return '';
    try {
      return decodeURIComponent(match[1]);
    } catch (e) {
      return '';
    }
  }

  // History changes can be refused (some browsers treat file:// pages as opaque origins); the
  // hash is a convenience, so a refusal is ignored.
  function setHash(hash) {
    try {
      history.replaceState(null, '', hash || window.location.pathname + window.location.search);
    } catch (e) {
      // The address bar keeps its old hash.
    }
  }

  function forgetHash() {
    if (hashStem()) setHash('');
  }

  let viewer = null;

  function openStem(stem) {
    if (!stem || !viewer || viewer.wants(stem)) return;
    if (typeof THREE === 'undefined' || !THREE.OrbitControls) {
      viewer.fail('The 3D view needs vendor/three.min.js and vendor/OrbitControls.js ' +
        'beside this page.');
      return;
    }
    const figure = figureOfStem(stem);
    if (!figure) {
      viewer.fail(`This page has no 3D scene "${stem}".`);
      return;
    }
    viewer.open(figure, figure.querySelector('button.view3d'));
  }

  // Entry point of scenes/STEM.js: hlScene({...}). The scene is filed under its script's STEM, or
  // under data.stem when called from elsewhere.
  window.hlScene = function (data) {
    const script = document.currentScript;
    const stem = (script && script.dataset.stem) || (data && data.stem) || '';
    if (viewer && stem) viewer.receive(stem, data);
  };

  function init() {
    const legend = document.getElementById('legend');
    if (legend) fillLegend(legend);
    const box = document.getElementById('viewer');
    if (!box) return;
    viewer = new RoomViewer(box);
    document.addEventListener('click', (e) => {
      const button = e.target.closest && e.target.closest('button.view3d');
      const figure = button && button.closest('figure[data-scene]');
      if (!figure) return;
      const stem = sceneStem(figure);
      setHash('#3d=' + encodeURIComponent(stem));
      openStem(stem);
    });
    document.addEventListener('keydown', (e) => {
      if (e.key === 'Escape' && viewer.isOpen()) viewer.close();
    });
    window.addEventListener('hashchange', () => openStem(hashStem()));
    window.addEventListener('resize', () => viewer.onResize());
    openStem(hashStem());
  }

  if (document.readyState === 'loading') {
    document.addEventListener('DOMContentLoaded', init);
  } else {
    init();
  }
})();
