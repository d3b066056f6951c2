"""Where a recording goes: an .rrd file, a spawned viewer, a web viewer, or several.

Rerun's ``save``/``spawn``/``serve_grpc`` each replace the stream's sinks, so the
outputs are collected here and set at once with ``RecordingStream.set_sinks``.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import quote

import rerun as rr

from primitives.exceptions import RecordingError

#: Port of the gRPC server a spawned native viewer listens on (Rerun's default).
SPAWN_PORT = 9876
#: Port of our own gRPC server when serving the web viewer.
DEFAULT_GRPC_PORT = 9877
#: Port of the HTTP server hosting the web viewer (Rerun's default).
DEFAULT_WEB_PORT = 9090


@dataclass(frozen=True)
class Outputs:
    """The sinks of one recording and what to tell the user about them.

    Attributes:
        sinks: The Rerun sinks to set on the stream.
        rrd: The .rrd file written, if any.
        web_url: The URL of the web viewer, if one is served.
        grpc_uri: The gRPC URI the web viewer reads from, if one is served.
    """

    sinks: tuple[object, ...]
    rrd: Path | None = None
    web_url: str | None = None
    grpc_uri: str | None = None


def open_outputs(
    rrd: str | Path | None,
    spawn: bool,
    serve_web: bool,
    *,
    grpc_port: int | None = None,
    web_port: int | None = None,
    open_browser: bool = False,
) -> Outputs:
    """Start what the outputs need (viewer process, servers) and build the sinks.

    Raises:
        RecordingError: The .rrd path's folder cannot be created, or a server fails.
    """
    sinks: list[object] = []
    path: Path | None = None
    if rrd is not None:
        path = Path(rrd)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise RecordingError(
                f"{path}: cannot create its folder: {exc}", where=str(path)
            ) from exc
        sinks.append(rr.FileSink(str(path)))
    if spawn:
        rr.spawn(port=SPAWN_PORT, connect=False)
        sinks.append(rr.GrpcSink(f"rerun+http://127.0.0.1:{SPAWN_PORT}/proxy"))
    web_url = grpc_uri = None
    if serve_web:
        gport = grpc_port if grpc_port is not None else DEFAULT_GRPC_PORT
        wport = web_port if web_port is not None else DEFAULT_WEB_PORT
        try:
            server = rr.GrpcServerSink(bind_ip="127.0.0.1", port=gport)
            grpc_uri = str(server.uri)
            sinks.append(server)
            rr.serve_web_viewer(web_port=wport, open_browser=open_browser, connect_to=grpc_uri)
        except Exception as exc:  # the bindings raise plain RuntimeError / ValueError
            raise RecordingError(
                f"cannot serve the web viewer on ports {wport} (http) / {gport} (grpc): {exc}",
                where="serve_web",
            ) from exc
        web_url = f"http://127.0.0.1:{wport}/?url={quote(grpc_uri, safe='')}"
        print(f"Rerun web viewer: {web_url}", file=sys.stdout, flush=True)
    return Outputs(sinks=tuple(sinks), rrd=path, web_url=web_url, grpc_uri=grpc_uri)
