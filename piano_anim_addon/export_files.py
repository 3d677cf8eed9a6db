"""The export's file formats, pure Python (no bpy): which extensions go to which of
Blender's exporters, and the JSON of a glTF 2.0 file, .glb (binary container) or .gltf
(JSON text), read and its animations renamed (``blender.export`` writes the file through
Blender's exporter, then names the clip).

GLB layout (glTF 2.0 spec, section 4.4): a 12-byte header (magic ``glTF``, version 2,
total length), then chunks of (length, type, data), the first of type ``JSON`` padded
with spaces to 4 bytes, the optional second ``BIN\\0``.
"""

import json
import os
import struct

from .score import PianoAnimError

# extension -> (Blender's exporter, its format option)
FORMATS = {".glb": ("gltf", "GLB"), ".gltf": ("gltf", "GLTF_SEPARATE"), ".fbx": ("fbx", None)}
MAX_SAMPLES_PER_FRAME = 8

GLB_MAGIC = b"glTF"
CHUNK_JSON = 0x4E4F534A
HEADER = struct.Struct("<4sII")
CHUNK = struct.Struct("<II")


class ExportError(PianoAnimError):
    """A performance that cannot be exported as asked; the message says why."""


class GltfFileError(ExportError):
    """Not a glTF file this module can read."""


def export_format(filepath) -> tuple:
    """(exporter, format option) by the file's extension; ExportError for any other."""
    ext = os.path.splitext(str(filepath))[1].lower()
    if ext not in FORMATS:
        raise ExportError(f"cannot export to {ext or 'a file without extension'!r}: use one of {', '.join(FORMATS)}")
    return FORMATS[ext]


def check_samples_per_frame(samples) -> int:
    """How often a frame the animation is sampled: 1 to MAX_SAMPLES_PER_FRAME."""
    if not (isinstance(samples, int) and 1 <= samples <= MAX_SAMPLES_PER_FRAME):
        raise ExportError(f"samples a frame must be 1 to {MAX_SAMPLES_PER_FRAME}, not {samples!r}")
    return samples


def _split_glb(data: bytes):
    if len(data) < HEADER.size + CHUNK.size:
        raise GltfFileError("too short for a .glb file")
    magic, version, length = HEADER.unpack_from(data)
    if magic != GLB_MAGIC or version != 2:
        raise GltfFileError("not a glTF 2.0 binary file")
    size, kind = CHUNK.unpack_from(data, HEADER.size)
    start = HEADER.size + CHUNK.size
    if kind != CHUNK_JSON or start + size > len(data):
        raise GltfFileError("the .glb's first chunk is not its JSON")
    return json.loads(data[start : start + size]), data[start + size : length]


def read_json(path) -> dict:
    """The glTF JSON of ``path`` (.glb or .gltf)."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] == GLB_MAGIC:
        return _split_glb(data)[0]
    try:
        return json.loads(data)
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise GltfFileError(f"not glTF JSON: {exc}") from None


def _glb(doc: dict, rest: bytes) -> bytes:
    text = json.dumps(doc, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    body = CHUNK.pack(len(text), CHUNK_JSON) + text + rest
    return HEADER.pack(GLB_MAGIC, 2, HEADER.size + len(body)) + body


def rename_animations(path, name: str) -> int:
    """Name every animation of the glTF file ``path`` ``name`` (in place); returns how many."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] == GLB_MAGIC:
        doc, rest = _split_glb(data)
    else:
        doc, rest = read_json(path), None
    animations = doc.get("animations", [])
    for animation in animations:
        animation["name"] = name
    out = _glb(doc, rest) if rest is not None else json.dumps(doc, indent=1).encode()
    with open(path, "wb") as f:
        f.write(out)
    return len(animations)
