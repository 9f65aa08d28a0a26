"""The cab display's web server: the page, its assets and one WebSocket, with aiohttp.

It runs its own asyncio loop on a thread of its own, so the ROS executor is never
blocked. Every `period_s` it sends the view model's snapshot to each page; a page sends
its button presses as `{"action": "mode" | "blast", "id": n, ...}` and gets
`{"reply": n, "success": ..., "message": ...}` back.
"""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable, Callable
import json
import logging
from pathlib import Path
import threading
from typing import Any

from aiohttp import WSMsgType, web

STATIC = Path(__file__).parent / 'static'
Snapshot = Callable[[], dict[str, Any]]
Action = Callable[[dict[str, Any]], Awaitable[dict[str, Any]]]


class CabServer:
    """Serves STATIC and /ws on host:port from a background thread."""

    def __init__(self, snapshot: Snapshot, action: Action, host: str, port: int,
                 period_s: float) -> None:
        self._snapshot, self._action = snapshot, action
        self._host, self._port, self._period = host, port, period_s
        self._loop = asyncio.new_event_loop()
        self._runner: web.AppRunner | None = None
        self._thread = threading.Thread(target=self._loop.run_forever, daemon=True)
        self.pages = 0
        """WebSocket connections open now."""

    @property
    def loop(self) -> asyncio.AbstractEventLoop:
        return self._loop

    def start(self) -> None:
        """Listen, or raise OSError (address in use, no permission)."""
        self._thread.start()
        asyncio.run_coroutine_threadsafe(self._start(), self._loop).result(timeout=10.0)

    def stop(self) -> None:
        if self._runner is not None:
            asyncio.run_coroutine_threadsafe(self._runner.cleanup(), self._loop).result(5.0)
        self._loop.call_soon_threadsafe(self._loop.stop)
        self._thread.join(timeout=5.0)

    async def _start(self) -> None:
        app = web.Application()
        app.router.add_get('/', self._index)
        app.router.add_get('/ws', self._websocket)
        app.router.add_static('/static/', STATIC, show_index=False)
        self._runner = web.AppRunner(app, access_log=None)
        await self._runner.setup()
        await web.TCPSite(self._runner, self._host, self._port).start()

    async def _index(self, _request: web.Request) -> web.FileResponse:
        return web.FileResponse(STATIC / 'index.html',
                                headers={'Cache-Control': 'no-cache'})

    async def _websocket(self, request: web.Request) -> web.WebSocketResponse:
        socket = web.WebSocketResponse(heartbeat=2.0)
        await socket.prepare(request)
        self.pages += 1
        sender = asyncio.create_task(self._send_snapshots(socket))
        try:
            async for message in socket:
                if message.type != WSMsgType.TEXT:
                    continue
                try:
                    press = json.loads(message.data)
                    reply = await self._action(press)
                except (ValueError, TypeError, KeyError) as error:
                    reply = {'reply': None, 'success': False, 'message': f'bad request: {error}'}
                await socket.send_json(reply)
        finally:
            sender.cancel()
            self.pages -= 1
        return socket

    async def _send_snapshots(self, socket: web.WebSocketResponse) -> None:
        while not socket.closed:
            try:
                await socket.send_json(self._snapshot())
            except ConnectionError:
                return
            except Exception:
                logging.getLogger('cab_display').exception('snapshot failed')
            await asyncio.sleep(self._period)
