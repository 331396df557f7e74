"""Where a sweep's results go: a local folder, or an fsspec URL (``s3://bucket/x``,
``gs://...``, ``file:///...``).

A sweep on a cluster gets each case's files back from the worker as bytes and
writes them here, on the client, so the workers never need the client's disk.
Within a case folder ``metrics.json`` is written last: its presence is what a
resumed sweep reads as "this case is done", so a case cut short mid-write is
simply redone.
"""

from __future__ import annotations

import os
from pathlib import Path

from zigrid_cli.errors import InputError


def is_url(out: str | Path) -> bool:
    return isinstance(out, str) and "://" in out


class LocalStore:
    """A folder on this machine; every file written atomically (temporary then rename)."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)
        self.local_root: Path | None = self.root

    def __str__(self) -> str:
        return str(self.root)

    def join(self, rel: str) -> str:
        return str(self.root / rel)

    def makedirs(self) -> None:
        self.root.mkdir(parents=True, exist_ok=True)

    def read_bytes(self, rel: str) -> bytes | None:
        p = self.root / rel
        return p.read_bytes() if p.is_file() else None

    def write_bytes(self, rel: str, data: bytes) -> None:
        p = self.root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        tmp = p.with_name(f".{p.name}.tmp{os.getpid()}")
        try:
            tmp.write_bytes(data)
            os.replace(tmp, p)
        finally:
            if tmp.exists():
                tmp.unlink()


class FsspecStore:
    """An fsspec file system and a root inside it. Object stores have no rename, but
    a single put is all-or-nothing there, which is what the rename buys locally."""

    def __init__(self, url: str) -> None:
        try:
            import fsspec
        except ImportError:
            raise InputError(f"{url}: an URL needs fsspec (pip install fsspec, plus the file system's "
                             "package, e.g. s3fs for s3://)", field="--out") from None
        try:
            self.fs, self.root = fsspec.core.url_to_fs(url)
        except ImportError as exc:
            raise InputError(f"{url}: {exc}".replace("\n", " "), field="--out") from None
        except (ValueError, OSError) as exc:
            raise InputError(f"{url}: cannot open this URL: {exc}", field="--out") from None
        self.url = url.rstrip("/")
        self.root = self.root.rstrip("/")
        self.local_root = None

    def __str__(self) -> str:
        return self.url

    def join(self, rel: str) -> str:
        return f"{self.url}/{rel}"

    def makedirs(self) -> None:
        try:
            self.fs.makedirs(self.root, exist_ok=True)
        except OSError as exc:
            raise InputError(f"cannot create {self.url}: {exc}", field="--out") from None

    def read_bytes(self, rel: str) -> bytes | None:
        path = f"{self.root}/{rel}"
        try:
            return self.fs.cat_file(path) if self.fs.isfile(path) else None
        except FileNotFoundError:
            return None

    def write_bytes(self, rel: str, data: bytes) -> None:
        path = f"{self.root}/{rel}"
        parent = path.rsplit("/", 1)[0]
        self.fs.makedirs(parent, exist_ok=True)
        protocols = self.fs.protocol if isinstance(self.fs.protocol, tuple) else (self.fs.protocol,)
        if {"file", "local"} & set(protocols):  # a local file system can rename: no torn file
            tmp = f"{parent}/.{path.rsplit('/', 1)[1]}.tmp{os.getpid()}"
            self.fs.pipe_file(tmp, data)
            self.fs.mv(tmp, path)
        else:
            self.fs.pipe_file(path, data)


def open_store(out: str | Path) -> LocalStore | FsspecStore:
    """A local folder for a path, an fsspec store for a URL (``file://`` included)."""
    if is_url(out):
        return FsspecStore(str(out))
    return LocalStore(Path(out))


def write_case(store: LocalStore | FsspecStore, name: str, files: dict[str, bytes]) -> None:
    """A case's files into ``<store>/<name>/``; ``metrics.json`` last (the done mark)."""
    for rel in sorted(files, key=lambda r: (r == "metrics.json", r)):
        store.write_bytes(f"{name}/{rel}", files[rel])


def folder_bytes(root: Path) -> dict[str, bytes]:
    """Every file under ``root`` by its relative POSIX path (what a worker sends back)."""
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}
