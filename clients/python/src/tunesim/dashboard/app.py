"""``tunesim-dashboard``: serves the tuning page for one running tunesim-server.

    tunesim-dashboard [--instance sim] [--lcm-url URL] [--key-file PATH] [--port 8765]

Serves on 127.0.0.1 and prints the URL with its token (open it once; a cookie keeps the
token). ``--host 0.0.0.0`` (or an interface address) exposes the page to the network: the
whole page, i.e. live state, frames, and control of the daemon (clock, tuning, revert and
replay) to whoever has the token, which is then derived from the daemon's key file
(token_auth.py), so exposing it grants no more than holding the key file already does.
Everything the page sends is checked again by the daemon, which names field, value and range.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import pathlib
import sys
from typing import Any, Optional

from fastapi import FastAPI, HTTPException, Request, WebSocket, WebSocketDisconnect
from fastapi.responses import FileResponse, RedirectResponse, Response
from fastapi.staticfiles import StaticFiles

from ..client import RequestError, TunesimError
from . import token_auth, tune_plot
from .bridge import CAMERAS, ROW_FIELDS, Bridge

WEB_DIR = pathlib.Path(__file__).resolve().parent / "web"
PUSH_INTERVAL_S = 0.03  # page updates at ~30 Hz: rows batched, well inside the 100 ms target


def uplot_dir() -> Optional[pathlib.Path]:
    """uPlot's dist/ as installed by scripts/web_deps.sh (npm ci from the lockfile)."""
    d = WEB_DIR / "node_modules" / "uplot" / "dist"
    return d if (d / "uPlot.iife.min.js").is_file() else None


def parameter_table() -> list[dict]:
    """tunesim.parameters() with infinite bounds as None (JSON has no infinity)."""
    import math

    import tunesim

    def finite(v):
        if isinstance(v, float) and not math.isfinite(v):
            return None
        return [finite(x) for x in v] if isinstance(v, list) else v

    return [{k: finite(v) for k, v in p.items()} for p in tunesim.parameters()]


def create_app(bridge: Bridge, token: str, parameters: list[dict], tune_tool: Optional[str] = None):
    app = FastAPI(title="tunesim-dashboard", docs_url=None, redoc_url=None, openapi_url=None)

    def authorised(cookies, query) -> bool:
        return (token_auth.token_matches(token, cookies.get(token_auth.COOKIE))
                or token_auth.token_matches(token, query.get("token")))

    @app.middleware("http")
    async def require_token(request: Request, call_next):
        if not authorised(request.cookies, request.query_params):
            return Response("tunesim-dashboard: a token is needed: open the URL with ?token=... that "
                            "tunesim-dashboard printed at start-up\n", status_code=403, media_type="text/plain")
        response = await call_next(request)
        if request.query_params.get("token"):
            response.set_cookie(token_auth.COOKIE, token, httponly=True, samesite="strict")
        return response

    @app.get("/")
    def index(request: Request):
        if request.query_params.get("token"):  # keep the token out of the address bar and history
            r = RedirectResponse("/", status_code=303)
            r.set_cookie(token_auth.COOKIE, token, httponly=True, samesite="strict")
            return r
        return FileResponse(WEB_DIR / "index.html", headers={"Cache-Control": "no-store"})

    app.mount("/static", StaticFiles(directory=WEB_DIR / "static"), name="static")
    if uplot_dir() is not None:
        app.mount("/uplot", StaticFiles(directory=uplot_dir()), name="uplot")

    def call(fn, *args):
        try:
            return fn(*args)
        except RequestError as e:
            raise HTTPException(400, detail=e.reply.error if e.reply is not None else str(e))
        except ValueError as e:
            raise HTTPException(400, detail=str(e))
        except TunesimError as e:
            raise HTTPException(504, detail=str(e))

    @app.get("/api/config")
    def config():
        return {"parameters": parameters, "cameras": list(CAMERAS), "row_fields": ROW_FIELDS,
                "instance": bridge.client.instance, "frame_size": list(bridge.frame_size), "max_fps": bridge.max_fps,
                "tune_plot": tune_tool is not None}

    @app.get("/api/tuning/plot.png")
    def tuning_plot():
        if tune_tool is None:
            raise HTTPException(404, detail="no tunesim-tune with --plot found (--tune-tool PATH)")
        toml = call(bridge.tuning).get("designer_toml", "")
        try:
            return Response(tune_plot.render(tune_tool, toml), media_type="image/png",
                            headers={"Cache-Control": "no-store"})
        except (RuntimeError, OSError) as e:
            raise HTTPException(500, detail=str(e))

    @app.get("/api/tuning")
    def tuning():
        return call(bridge.tuning)

    @app.post("/api/tuning")
    async def set_tuning(request: Request):
        body = await request.json()
        if not isinstance(body, dict) or not isinstance(body.get("key"), str) or "value" not in body:
            raise HTTPException(400, detail='body must be {"key": "section.name", "value": number or list}')
        return await asyncio.to_thread(call, bridge.set_parameter, body["key"], body["value"])

    @app.get("/api/history")
    def history():
        return call(bridge.history)

    @app.post("/api/control/{action}")
    async def control(action: str, request: Request):
        body = await request.json() if (await request.body()) else {}
        if not isinstance(body, dict):
            raise HTTPException(400, detail="body must be a JSON object")
        return await asyncio.to_thread(call, bridge.control, action, body)

    @app.post("/api/camera/{camera}")
    def camera(camera: str):
        call(bridge.set_camera, camera)
        return {"camera": camera}

    @app.get("/frame.png")
    def frame():
        png, info = bridge.frame_png()
        if png is None:
            return Response(status_code=204)
        return Response(png, media_type="image/png", headers={"Cache-Control": "no-store",
                                                               "X-Frame-Tick": str(info.get("tick", -1))})

    @app.websocket("/ws")
    async def ws(websocket: WebSocket):
        # Middleware does not see WebSockets: the same token check, and the page's own origin
        # only (a cookie alone would let another site's page open this socket).
        origin = websocket.headers.get("origin", "")
        host = websocket.headers.get("host", "")
        if not authorised(websocket.cookies, websocket.query_params) or (origin and origin.split("//", 1)[-1] != host):
            await websocket.close(code=1008)
            return
        await websocket.accept()
        key = object()
        bridge.page_joined(key)
        last_frame = -1
        try:
            while True:
                await asyncio.sleep(PUSH_INTERVAL_S)
                rows, events, summary, frame_info = bridge.take(key)
                msg: dict[str, Any] = {"summary": summary}
                if rows:
                    msg["rows"] = rows
                if events:
                    msg["events"] = events
                if frame_info.get("id", 0) != last_frame or "error" in frame_info:
                    msg["frame"] = frame_info
                    last_frame = frame_info.get("id", 0)
                await websocket.send_text(json.dumps(msg))
        except WebSocketDisconnect:
            pass
        finally:
            bridge.page_left(key)

    return app


def _parse(argv):
    from ..client import default_key_path

    p = argparse.ArgumentParser(prog="tunesim-dashboard", description=__doc__.split("\n\n")[0])
    p.add_argument("--instance", default="sim", help="server instance (channels TUNESIM/<instance>/...)")
    p.add_argument("--lcm-url", default=None, help="LCM URL (default: the daemon's host-local URL)")
    p.add_argument("--key-file", default=None, help=f"the daemon's key file (default {default_key_path()})")
    p.add_argument("--insecure", action="store_true", help="for a daemon run with --insecure (loopback only)")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to serve on (default 127.0.0.1); another exposes the page and control of "
                        "the daemon to the network, with a token derived from the key file")
    p.add_argument("--port", type=int, default=8765, help="TCP port, [1, 65535] (default 8765)")
    p.add_argument("--token", default=None, help="use this token instead of a random one (loopback only)")
    p.add_argument("--print-token", action="store_true",
                   help="print the token of an exposed dashboard (from the key file) and exit")
    p.add_argument("--max-fps", type=float, default=10.0, help="frames per second fetched, [0, 60] (0: none)")
    p.add_argument("--tune-tool", default=None,
                   help="tunesim-tune for the tuning plot (default: on PATH; used when it has --plot)")
    p.add_argument("--frame-size", default="640x360", help="frame WIDTHxHEIGHT (default 640x360)")
    a = p.parse_args(argv)
    errors = []
    if not 1 <= a.port <= 65535:
        errors.append(f"--port = {a.port} out of range [1, 65535]")
    if not 0 <= a.max_fps <= 60:
        errors.append(f"--max-fps = {a.max_fps} out of range [0, 60]")
    try:
        w, h = (int(x) for x in a.frame_size.lower().split("x"))
        if not (16 <= w <= 3840 and 16 <= h <= 2160):
            raise ValueError
        a.frame_size = (w, h)
    except ValueError:
        errors.append(f"--frame-size = '{a.frame_size}' must be WIDTHxHEIGHT, width [16, 3840], height [16, 2160]")
    exposed = not token_auth.is_loopback(a.host)
    if exposed and a.insecure:
        errors.append(f"--host = {a.host} exposes the page to the network: not with --insecure (no key to protect it)")
    if exposed and a.token:
        errors.append(f"--host = {a.host}: the token is derived from the key file, --token is for loopback only")
    if errors:
        p.error("; ".join(errors))
    a.exposed = exposed
    return a


def main(argv=None) -> int:
    a = _parse(argv)
    from ..client import Client, KeyFileError, default_key_path

    if a.print_token:
        try:
            print(token_auth.key_token(_load_key(a.key_file or default_key_path())))
        except KeyFileError as e:
            print(f"tunesim-dashboard: {e}", file=sys.stderr)
            return 2
        return 0
    import uvicorn

    try:
        client = Client(a.lcm_url, a.instance, key_file=a.key_file, insecure=a.insecure)
        token = token_auth.key_token(_load_key(client.key_file)) if a.exposed else (a.token or token_auth.random_token())
    except (KeyFileError, OSError, ValueError) as e:
        print(f"tunesim-dashboard: {e}", file=sys.stderr)
        return 2
    bridge = Bridge(client, max_fps=a.max_fps, frame_size=a.frame_size)
    app = create_app(bridge, token, parameter_table(), tune_plot.find_tool(a.tune_tool))
    shown = "127.0.0.1" if a.host in ("127.0.0.1", "localhost") else a.host
    print(f"tunesim-dashboard: instance '{a.instance}' on {client.lcm_url}", flush=True)
    if a.exposed:
        print(f"tunesim-dashboard: EXPOSED on {a.host}:{a.port}: live state, frames and control of the daemon "
              "for whoever has the token (derived from the key file: tunesim-dashboard --print-token)", flush=True)
    if not uplot_dir():
        print("tunesim-dashboard: uPlot is not installed (run scripts/web_deps.sh): the page has no plots",
              file=sys.stderr, flush=True)
    print(f"tunesim-dashboard: open http://{shown}:{a.port}/?token={token}", flush=True)
    try:
        uvicorn.run(app, host=a.host, port=a.port, log_level="warning", ws="websockets-sansio")
    finally:
        bridge.close()
        client.close()
    return 0


def _load_key(path: str) -> bytes:
    from .._auth import load_key_file

    return load_key_file(path)


if __name__ == "__main__":
    sys.exit(main())
