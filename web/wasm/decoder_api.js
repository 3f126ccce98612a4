// Module.decode(bytes): appended inside the emscripten factory (--post-js), so it sees the heap
// views and the exported functions of hfdraco_wasm.cc. Every call copies the input into the
// WebAssembly heap, decodes, copies the results out into JavaScript-owned typed arrays and
// frees everything it allocated, on success and on error alike.

var HFD_ATTRIBUTE_NAMES = ['POSITION', 'NORMAL', 'COLOR', 'TEXCOORD', 'GENERIC'];
// draco::DataType -> [typed array, glTF componentType or 0]
var HFD_DATA_TYPES = {
  1: [Int8Array, 5120], 2: [Uint8Array, 5121], 3: [Int16Array, 5122], 4: [Uint16Array, 5123],
  5: [Int32Array, 0], 6: [Uint32Array, 5125], 7: [BigInt64Array, 0], 8: [BigUint64Array, 0],
  9: [Float32Array, 5126], 10: [Float64Array, 0], 11: [Uint8Array, 0],
};

function hfdCString(ptr) {
  if (!ptr) return '';
  var end = ptr;
  while (HEAPU8[end]) ++end;
  return new TextDecoder().decode(HEAPU8.subarray(ptr, end));
}

// Copies `bytes` bytes at `ptr` into a new typed array of type `Type`.
function hfdCopy(Type, ptr, bytes) {
  var out = new Type(bytes / Type.BYTES_PER_ELEMENT);
  new Uint8Array(out.buffer).set(HEAPU8.subarray(ptr, ptr + bytes));
  return out;
}

// Bytes allocated on the heap (tests check that decode() returns to the same value).
Module['heapInUse'] = function () { return _hfd_heap_in_use() >>> 0; };
// Size of the WebAssembly memory. It never shrinks: after a file that declared huge arrays,
// drop the instance (the worker of GLTFHfdracoExtension.js does) to give the memory back.
Module['memoryBytes'] = function () { return HEAPU8.length; };

Module['decode'] = function (input) {
  var bytes;
  if (input instanceof Uint8Array) bytes = input;
  else if (input instanceof ArrayBuffer) bytes = new Uint8Array(input);
  else if (ArrayBuffer.isView(input)) bytes = new Uint8Array(input.buffer, input.byteOffset, input.byteLength);
  else throw new TypeError('decode() takes a Uint8Array, an ArrayBuffer or a typed array');

  var inputPtr = _malloc(Math.max(1, bytes.length));
  if (!inputPtr) throw new Error('out of memory: cannot copy ' + bytes.length + ' bytes into the decoder');
  var handle = 0;
  try {
    HEAPU8.set(bytes, inputPtr);
    handle = _hfd_decode(inputPtr, bytes.length);
    if (!handle) throw new Error('out of memory while decoding');
    var error = _hfd_error(handle);
    if (error) throw new Error(hfdCString(error));

    var result = {
      method: hfdCString(_hfd_method(handle)),
      pointCount: _hfd_num_points(handle) >>> 0,
      positions: null,
      attributes: {},
      attributeList: [],
    };
    var seen = {};
    var count = _hfd_num_arrays(handle);
    for (var i = 0; i < count; ++i) {
      var type = _hfd_array_field(handle, i, 0);
      var dataType = HFD_DATA_TYPES[_hfd_array_field(handle, i, 1)];
      var byteLength = _hfd_array_field(handle, i, 5) >>> 0;
      var array = hfdCopy(dataType[0], _hfd_array_data(handle, i), byteLength);
      var base = HFD_ATTRIBUTE_NAMES[type] || 'GENERIC';
      var name = base;
      if (base !== 'POSITION' && base !== 'NORMAL') {
        // glTF semantics: COLOR_0, TEXCOORD_0, ... (Draco's GENERIC as _GENERIC_0, ...).
        seen[base] = (seen[base] || 0);
        name = (base === 'GENERIC' ? '_GENERIC_' : base + '_') + seen[base]++;
      } else if (seen[base]) {
        name = '_' + base + '_' + seen[base]++;
      } else {
        seen[base] = 1;
      }
      var info = {
        name: name,
        uniqueId: _hfd_array_field(handle, i, 4) >>> 0,
        itemSize: _hfd_array_field(handle, i, 2),
        normalized: _hfd_array_field(handle, i, 3) !== 0,
        componentType: dataType[1],
        array: array,
      };
      result.attributeList.push(info);
      if (i === 0) result.positions = array;
      else result.attributes[name] = array;
    }
    var faces = _hfd_num_faces(handle) >>> 0;
    if (faces > 0) {
      result.faceCount = faces;
      result.indices = hfdCopy(Uint32Array, _hfd_indices(handle), faces * 12);
    }
    return result;
  } finally {
    if (handle) _hfd_free(handle);
    _free(inputPtr);
  }
};
