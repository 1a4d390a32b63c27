"""Versioned JSON documents written by the Python layer ({"format": "hmmotion", "type": ..., "version": ...}):
atomic writes and size-capped, header-checked reads. (HMM model files themselves go through the C++ io layer.)"""
from __future__ import annotations

import json
import os
import tempfile

from hmmotion._core import ModelFileError


def atomic_write(path: str, text: str) -> None:
    """Write `text` to a temporary file in the same folder, fsync it and rename it over `path`."""
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".hmmotion-", dir=folder)
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def write_document(path, doc_type: str, version: int, body: dict) -> None:
    atomic_write(str(path), json.dumps({"format": "hmmotion", "type": doc_type, "version": version, **body}))


def read_document(path, doc_type: str, version: int, limit_mib: int = 256) -> dict:
    """The JSON object in `path` after checking its header; ModelFileError (naming the file) otherwise."""
    path = str(path)
    limit = limit_mib * 1024 * 1024
    try:
        with open(path, "rb") as f:
            raw = f.read(limit + 1)
    except OSError as e:
        raise ModelFileError(f"{path}: cannot read ({e.strerror})") from None
    if len(raw) > limit:
        raise ModelFileError(f"{path}: larger than {limit_mib} MiB; refusing to parse")
    try:
        doc = json.loads(raw)
    except (ValueError, RecursionError) as e:
        raise ModelFileError(f"{path}: not valid JSON ({e})") from None
    if not isinstance(doc, dict) or doc.get("format") != "hmmotion" or doc.get("type") != doc_type:
        raise ModelFileError(f"{path}: not an hmmotion {doc_type.replace('_', ' ')} file")
    v = doc.get("version")
    if not isinstance(v, int) or isinstance(v, bool) or v < 1 or v > version:
        raise ModelFileError(f"{path}: version {v!r} is not one this hmmotion reads (1..{version})")
    return doc
