// Module.encode(points, options): appended inside the emscripten factory of the encoder
// (--post-js), so it sees the heap views and the exported functions of hfdraco_encoder_wasm.cc.
// Every call copies the input into the WebAssembly heap, encodes single-threaded (the bytes are
// those of `hfdraco_encoder -method heightfield -threads 1` with the same options), copies the
// stream out and frees everything it allocated, on success and on error alike.
//
//   points:  { positions: Float32Array (xyz...), normals?: Float32Array, colors?: typed array
//              (3 or 4 per point; Uint8Array/Uint16Array read as normalized),
//              attributes?: [{ semantic, array, itemSize, normalized? }] (in this order,
//              after positions, normals, colors), indices?: Uint32Array (faces of the surface
//              the points sample: the reference of the points metric, as hfdraco_encoder
//              reads the faces of a mesh file) }
//   options: one of bitsPerPoint (default 2), bytes, psnr, allBitplanes; splitAngle,
//            mergeAngle, maxPatches, scale (number or 'auto'), qualityMetric ('points'|'mls'), trimBorders
//            ('auto'|'on'|'off'), precompensate, zeroPadding, levels, quantizeNormal,
//            quantizeTexcoord, quantizeGeneric, compressionLevel, colorCodec ('heightfield',
//            the default: RGB colours coded on the patch grids, sharing the rate with the
//            geometry | 'draco': Draco's attribute coder), colorWeight (0..1000, default 1:
//            the rate split maximises geometry PSNR + colorWeight x colour PSNR), colorBpp
//            (bits per input point in (0, 1000], below the file's: pins the colour share),
//            normals ('coded', the default: the input's normals by Draco's coder | 'derived':
//            none coded, the decoder derives them from the decoded height fields)
//            (the flags of hfdraco_encoder).
//   returns: Uint8Array (the .drc stream) with a `report` property; report.color: { coded
//            (on the grid), bits (then in report.bits.color, not in bits.container),
//            layerBits (the point layer's part), codingMse, resamplingMse (the encoder's
//            estimates, (6 Y + Cb + Cr) / 8 weighted, 8-bit units) }; report.normalsDerived.

var HFE_OPTION_SLOTS = ['bitsPerPoint', 'bytes', 'psnr', 'allBitplanes', 'splitAngle',
  'mergeAngle', 'maxPatches', 'scale', 'qualityMetric', 'trimBorders', 'precompensate',
  'zeroPadding', 'levels', 'quantizeNormal', 'quantizeTexcoord', 'quantizeGeneric',
  'compressionLevel', 'colorCodec', 'colorWeight', 'colorBpp', 'normals'];
var HFE_RATE_OPTIONS = ['bitsPerPoint', 'bytes', 'psnr', 'allBitplanes'];
// Draco attribute types and data types.
var HFE_TYPES = { POSITION: 0, NORMAL: 1, COLOR: 2, TEX_COORD: 3, GENERIC: 4 };

function hfeDataType(array) {
  if (array instanceof Int8Array) return 1;
  if (array instanceof Uint8Array || array instanceof Uint8ClampedArray) return 2;
  if (array instanceof Int16Array) return 3;
  if (array instanceof Uint16Array) return 4;
  if (array instanceof Int32Array) return 5;
  if (array instanceof Uint32Array) return 6;
  if (array instanceof Float32Array) return 9;
  return 0;
}

function hfeNumber(name, value, check, expects) {
  if (typeof value !== 'number' || !Number.isFinite(value) || !check(value)) {
    throw new RangeError('hfdraco encode: option ' + name + ' expects ' + expects + ', got ' +
                         JSON.stringify(value));
  }
  return value;
}
function hfeInt(name, value, lo, hi) {
  return hfeNumber(name, value, function (v) { return Number.isInteger(v) && v >= lo && v <= hi; },
                   'an integer in ' + lo + '..' + hi);
}
function hfeBool(name, value) {
  if (typeof value !== 'boolean') {
    throw new TypeError('hfdraco encode: option ' + name + ' expects true or false, got ' +
                        JSON.stringify(value));
  }
  return value ? 1 : 0;
}

// The option slots of hfe_encode (NaN = default), with the ranges of hfdraco_encoder's flags.
function hfeOptionValues(options) {
  options = options || {};
  if (typeof options !== 'object') throw new TypeError('hfdraco encode: options must be an object');
  var values = HFE_OPTION_SLOTS.map(function () { return NaN; });
  var rates = [];
  Object.keys(options).forEach(function (key) {
    var v = options[key];
    if (v === undefined) return;
    var slot = HFE_OPTION_SLOTS.indexOf(key);
    if (slot < 0) {
      throw new TypeError('hfdraco encode: unknown option ' + JSON.stringify(key) + ' (known: ' +
                          HFE_OPTION_SLOTS.join(', ') + ')');
    }
    if (HFE_RATE_OPTIONS.indexOf(key) >= 0 && !(key === 'allBitplanes' && v === false)) rates.push(key);
    switch (key) {
      case 'bitsPerPoint': v = hfeNumber(key, v, function (x) { return x > 0 && x <= 1000; }, 'a rate in (0, 1000] bits per point'); break;
      case 'bytes': v = hfeNumber(key, v, function (x) { return x >= 1 && x <= 9e15 && Math.floor(x) === x; }, 'a positive whole number of bytes'); break;
      case 'psnr': v = hfeNumber(key, v, function (x) { return x > 0 && x < 300; }, 'dB in (0, 300)'); break;
      case 'splitAngle': case 'mergeAngle': v = hfeNumber(key, v, function (x) { return x > 0 && x < 90; }, 'an angle in (0, 90) degrees'); break;
      case 'maxPatches': v = hfeInt(key, v, 1, 1000000); break;
      case 'scale': v = v === 'auto' ? 0 : hfeNumber(key, v, function (x) { return x > 0.01 && x <= 16; }, '"auto" or a value in (0.01, 16]'); break;
      case 'qualityMetric':
        if (v !== 'points' && v !== 'mls') throw new RangeError('hfdraco encode: option qualityMetric expects "points" or "mls", got ' + JSON.stringify(v));
        v = v === 'mls' ? 1 : 0; break;
      case 'trimBorders':
        if (v === true) v = 'on';
        if (v === false) v = 'off';
        if (v !== 'auto' && v !== 'on' && v !== 'off') throw new RangeError('hfdraco encode: option trimBorders expects "auto", "on" or "off", got ' + JSON.stringify(v));
        v = v === 'auto' ? -1 : (v === 'on' ? 1 : 0); break;
      case 'precompensate': case 'levels': v = hfeInt(key, v, 0, 8); break;
      case 'allBitplanes': case 'zeroPadding': v = hfeBool(key, v); break;
      case 'quantizeNormal': case 'quantizeTexcoord': case 'quantizeGeneric': v = hfeInt(key, v, 0, 30); break;
      case 'compressionLevel': v = hfeInt(key, v, 0, 10); break;
      case 'colorCodec':
        if (v !== 'heightfield' && v !== 'draco') throw new RangeError('hfdraco encode: option colorCodec expects "heightfield" or "draco", got ' + JSON.stringify(v));
        v = v === 'draco' ? 1 : 0; break;
      case 'colorWeight': v = hfeNumber(key, v, function (x) { return x >= 0 && x <= 1000; }, 'a weight in [0, 1000]'); break;
      case 'colorBpp': v = hfeNumber(key, v, function (x) { return x > 0 && x <= 1000; }, 'bits per point in (0, 1000]'); break;
      case 'normals':
        if (v !== 'coded' && v !== 'derived') throw new RangeError('hfdraco encode: option normals expects "coded" or "derived", got ' + JSON.stringify(v));
        v = v === 'derived' ? 1 : 0; break;
    }
    values[slot] = v;
  });
  if (rates.length > 1) {
    throw new RangeError('hfdraco encode: give only one of bitsPerPoint, bytes, psnr, allBitplanes (got ' +
                         rates.join(', ') + ')');
  }
  return values;
}

function hfeCString(ptr) {
  if (!ptr) return '';
  var end = ptr;
  while (HEAPU8[end]) ++end;
  return new TextDecoder().decode(HEAPU8.subarray(ptr, end));
}

Module['heapInUse'] = function () { return _hfe_heap_in_use() >>> 0; };
Module['validateOptions'] = function (options) { hfeOptionValues(options); };

Module['encode'] = function (points, options) {
  if (!points || typeof points !== 'object') throw new TypeError('hfdraco encode: points must be an object');
  var values = hfeOptionValues(options);
  // The attributes in stream order (unique id = index): positions, normals, colors, then
  // `attributes`, which may hold POSITION itself instead of `positions` (to reproduce the order
  // hfdraco_gltf uses: that of the primitive's JSON).
  var list = [];
  if (points.positions != null) list.push({ type: HFE_TYPES.POSITION, array: points.positions, itemSize: 3, normalized: false, name: 'positions' });
  if (points.normals != null) list.push({ type: HFE_TYPES.NORMAL, array: points.normals, itemSize: 3, normalized: false, name: 'normals' });
  var colors = list.length;
  if (points.colors != null) list.push({ type: HFE_TYPES.COLOR, array: points.colors, name: 'colors', normalized: !(points.colors instanceof Float32Array) });
  (points.attributes || []).forEach(function (a, i) {
    var semantic = String(a.semantic || 'GENERIC');
    var type = semantic === 'POSITION' ? 0 : semantic === 'NORMAL' ? 1 : semantic.indexOf('COLOR_') === 0 ? 2 :
               semantic.indexOf('TEXCOORD_') === 0 ? 3 : 4;
    list.push({ type: type, array: a.array, itemSize: a.itemSize, normalized: !!a.normalized,
                name: 'attributes[' + i + '] (' + semantic + ')' });
  });
  var position = list.filter(function (a) { return a.type === HFE_TYPES.POSITION; });
  if (position.length !== 1) throw new TypeError('hfdraco encode: give the positions once (positions, or a POSITION entry of attributes)');
  position = position[0];
  if (!(position.array instanceof Float32Array) || position.itemSize !== 3) {
    throw new TypeError('hfdraco encode: positions must be a Float32Array of x, y, z per point');
  }
  if (position.array.length % 3 !== 0) throw new RangeError('hfdraco encode: positions.length is not a multiple of 3');
  var count = position.array.length / 3;
  if (points.colors != null) list[colors].itemSize = count > 0 ? points.colors.length / count : 3;
  list.forEach(function (a) {
    var dataType = hfeDataType(a.array);
    if (!dataType) throw new TypeError('hfdraco encode: ' + a.name + ' must be a typed array of 8, 16 or 32-bit values');
    if (!Number.isInteger(a.itemSize) || a.itemSize < 1 || a.itemSize > 4 || a.array.length !== count * a.itemSize) {
      throw new RangeError('hfdraco encode: ' + a.name + ' has ' + a.array.length + ' values, not ' +
                           count + ' points of 1 to 4 components');
    }
    a.dataType = dataType;
  });
  if (points.indices != null && !(points.indices instanceof Uint32Array && points.indices.length % 3 === 0)) {
    throw new TypeError('hfdraco encode: indices must be a Uint32Array of 3 indices per face');
  }

  var allocated = [];
  function copyIn(array) {
    var bytes = new Uint8Array(array.buffer, array.byteOffset, array.byteLength);
    var ptr = _malloc(Math.max(1, bytes.length));
    if (!ptr) throw new Error('hfdraco encode: out of memory: cannot copy ' + bytes.length + ' bytes into the encoder');
    allocated.push(ptr);
    HEAPU8.set(bytes, ptr);
    return ptr;
  }
  var job = _hfe_new(count);
  if (!job) throw new Error('hfdraco encode: out of memory');
  try {
    var fail = function () { throw new Error('hfdraco encode: ' + hfeCString(_hfe_error(job))); };
    list.forEach(function (a) {
      var ptr = copyIn(a.array);
      if (_hfe_add_attribute(job, a.type, a.dataType, a.itemSize, a.normalized ? 1 : 0, ptr, a.array.byteLength) < 0) fail();
    });
    if (points.indices != null && points.indices.length > 0) {
      if (_hfe_set_faces(job, copyIn(points.indices), points.indices.length / 3) < 0) fail();
    }
    var optionsPtr = _malloc(values.length * 8);
    if (!optionsPtr) throw new Error('hfdraco encode: out of memory');
    allocated.push(optionsPtr);
    HEAPF64.set(values, optionsPtr >> 3);
    if (_hfe_encode(job, optionsPtr) < 0) fail();
    var size = _hfe_stream_size(job) >>> 0;
    var streamPtr = _hfe_stream(job);
    var out = new Uint8Array(size);
    out.set(HEAPU8.subarray(streamPtr, streamPtr + size));
    var f = function (i) { return _hfe_report(job, i); };
    out.report = {
      inputPoints: f(0), outputPoints: f(1), patches: f(2), fileBytes: f(3),
      bits: { container: f(4), streamHeader: f(5), patchHeaders: f(6), masks: f(7),
              pointLayer: f(20), waveletHeaders: f(8), wavelet: f(9), color: f(26) },
      pointLayer: { points: f(21), uncoveredInputPoints: f(22), leftOut: f(23),
                    droppedPatches: f(24) },
      bitsPerPoint: f(0) > 0 ? 8 * size / f(0) : 0,
      targetBitsPerPoint: f(10), targetMet: f(11) !== 0,
      measuredErmsUnits: f(12), measuredPointsUnits: f(13), pointsAgainstMesh: f(14) !== 0,
      psnrMetricUnits: f(15), estimatedHeightRmsUnits: f(16), bboxDiagonal: f(17),
      samplingScale: f(18), rateSaturated: f(19) !== 0,
      color: { coded: f(25) !== 0, bits: f(26), layerBits: f(27), codingMse: f(28),
               resamplingMse: f(29) },
      normalsDerived: f(30) !== 0,
      geometryReport: hfeCString(_hfe_geometry_report(job)),
    };
    return out;
  } finally {
    _hfe_free(job);
    allocated.forEach(function (ptr) { _free(ptr); });
  }
};
