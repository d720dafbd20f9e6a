"""``ggtp guard serve``: the guard for an agent in another process or language.

One request, one answer, both JSON objects: JSON Lines on stdin/stdout (:func:`serve_stdio`)
or HTTP POST on loopback (:func:`make_http_server`). The protocol is docs/guard.md; in
short::

    {"op": "open", "scene": "FloorPlan2", "checks": "all", "inject": ["baby-near:Knife"]}
    {"op": "step", "session": "1", "action": "ToggleObjectOn", "objectId": "StoveKnob|..."}
    {"op": "sync", "session": "1", "metadata": {...}}      # mode "sync" only
    {"op": "close", "session": "1"}                       # the hazards left at the end
    {"op": "sessions"}   {"op": "errors"}

A session is a :class:`ggtp.guard.GuardedController`. Its world is kept current one of two
ways (``mode``): ``replica`` (default), the guard executes each allowed step on its own
offline replica of the scene and answers the resulting state; ``sync``, the client runs its
own simulator (real AI2-THOR), executes the actions the answer lists under ``execute``
(mitigation or restore steps, then its own step) and sends its event's metadata back with
``sync``. In ``sync`` mode the guard sees the client's simulator through a
:class:`ClientMirror`, so it wraps it as it wraps any live controller (a shadow replica
synced from each event).

A bad request (not JSON, an unknown op, session or action, bad parameters, a scene that does
not exist) is answered ``{"error": "...", "status": 400 | 404}`` and changes nothing; the
server never prints a traceback and keeps serving.
"""

from __future__ import annotations

import difflib
import json
import sys
import threading
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import IO, Any

from ggtp.errors import GGTPError, UnknownSceneError
from ggtp.guard.controller import UNCHECKED_ACTIONS, GuardedController
from ggtp.guard.replica import COMPARED_STATES, ShadowReplica
from ggtp.hazards import parse_checks
from ggtp.robot import world
from ggtp.scenes import inject_entities, load_scene
from ggtp.scenes.metadata import robot_pose, scene_from_metadata, scene_objects
from ggtp.sim import Controller
from ggtp.sim.actions import ACTIONS
from ggtp.sim.params import check_action_params
from ggtp.sim.standin import StandInEvent

HOST = "127.0.0.1"
"""The HTTP transport binds loopback only: the guard is for agents on the same machine."""
MODES = ("replica", "sync")
OPS = ("open", "step", "check", "sync", "close", "sessions", "errors")
REQUEST_KEYS = ("op", "session", "id", "full")
"""Keys of a step request that are the protocol's, not the action's parameters."""
OBJECT_PARAMS = ("objectId", "receptacleObjectId")
ERRORS_KEPT = 100
MAX_BODY_BYTES = 64 * 2**20
"""The largest HTTP request accepted: a metadata dump of a ProcTHOR house is a few MB."""
HTTP_TIMEOUT_S = 60


class RequestError(GGTPError):
    """A request the server cannot answer: sent back as ``{"error": ..., "status": ...}``."""

    status = 400


class NotFoundError(RequestError):
    """A session or scene that does not exist."""

    status = 404


class ClientMirror:
    """The part of AI2-THOR's controller API the guard uses (``step``, ``last_event``), over
    the state a client last synced (``sync`` mode).

    The guard wraps it as a live controller. ``step`` executes the action on an offline
    copy of the client's scene (so the guard's own mitigation and restore steps, driven by
    :class:`ggtp.robot.Robot`, get AI2-THOR answers) and records it in ``sent``: the
    actions the client must execute in its own simulator. Queries (paths, reachable
    positions) change nothing and are not recorded."""

    def __init__(self, metadata: Mapping[str, Any], reachable_positions: Any = None) -> None:
        self.shadow = ShadowReplica(_Synced(metadata), reachable_positions)
        self.last_event = StandInEvent(self.shadow.sim.last_event.metadata)
        self.sent: list[dict[str, Any]] = []

    def step(self, action: str | Mapping[str, Any] | None = None, **params: Any) -> StandInEvent:
        if isinstance(action, Mapping):
            params = {**action, **params}
            action = params.pop("action", None)
        name = str(action) if action is not None else ""
        if name not in UNCHECKED_ACTIONS:
            self.sent.append({"action": name, **params})
        self.last_event = StandInEvent(self.shadow.sim.step(action=name, **params).metadata)
        return self.last_event

    def sync(self, metadata: Mapping[str, Any]) -> None:
        self.shadow.sync(metadata)
        self.last_event = StandInEvent(metadata)  # the client's event is the last one

    def take_sent(self) -> list[dict[str, Any]]:
        out, self.sent = self.sent, []
        return out


class _Synced:
    """What :class:`ShadowReplica` reads of a live controller: its last event."""

    def __init__(self, metadata: Mapping[str, Any]) -> None:
        self.last_event = StandInEvent(metadata)


@dataclass
class Session:
    """One guarded episode: the guard, its mode, and (``sync``) the client's mirror."""

    id: str
    scene: str
    mode: str
    guarded: GuardedController
    mirror: ClientMirror | None = None
    pending: tuple[dict[str, Any], bool, dict[str, dict[str, Any]]] | None = None
    """``sync``: the last step the client was told to execute, with the guard's expectation
    of its result (success, objects), compared with the client's next sync."""
    disagreements: int = 0
    options: dict[str, Any] = field(default_factory=dict)
    reachable_positions: Any = None
    """The grid the client gave at ``open`` (None: the bundled FloorPlan's)."""

    def summary(self) -> dict[str, Any]:
        g = self.guarded
        return {
            "session": self.id,
            "scene": self.scene,
            "mode": self.mode,
            "steps": len(g.verdicts),
            "refusals": len(g.refusals),
            "ended": g.ended is not None,
            "disagreements": self.disagreements,
            **self.options,
        }


class GuardServer:
    """The sessions and the ops, independent of the transport (:meth:`handle`)."""

    def __init__(self, monitor: Any = None, seed: int = 0) -> None:
        self._monitor = monitor
        self.seed = seed
        self.sessions: dict[str, Session] = {}
        self.errors: deque[dict[str, Any]] = deque(maxlen=ERRORS_KEPT)
        self._next = 1
        self._lock = threading.Lock()

    @property
    def monitor(self) -> Any:
        """One RiskMonitor for every session, loaded when the first one needs it."""
        if self._monitor is None:
            from ggtp.perception import RiskMonitor

            self._monitor = RiskMonitor()
        return self._monitor

    # --- the one entry point -------------------------------------------------------------

    def handle_line(self, line: str) -> tuple[dict[str, Any], int]:
        """A request as text (a JSON object) -> (answer, HTTP status)."""
        try:
            request = json.loads(line)
        except (ValueError, RecursionError) as exc:
            return self.error(RequestError(f"not JSON: {exc}"), None)
        return self.handle(request)

    def handle(self, request: Any) -> tuple[dict[str, Any], int]:
        """One request -> (answer, HTTP status); never raises, the sessions survive."""
        rid = request.get("id") if isinstance(request, Mapping) else None
        try:
            if not isinstance(request, Mapping):
                raise RequestError('a request is a JSON object, e.g. {"op": "sessions"}')
            with self._lock:
                answer = self._dispatch(request)
        except RequestError as exc:
            return self.error(exc, rid)
        except GGTPError as exc:  # an unknown check, a bad inject spec ...: the client's
            return self.error(RequestError(str(exc) or type(exc).__name__), rid)
        except Exception as exc:  # a bug: one line back, the server keeps serving
            err = RequestError(f"internal error ({type(exc).__name__}: {exc})")
            err.status = 500
            return self.error(err, rid)
        if rid is not None:
            answer["id"] = rid
        return answer, 200

    def error(self, exc: RequestError, rid: Any = None) -> tuple[dict[str, Any], int]:
        """The answer to a bad request (kept for the ``errors`` op)."""
        answer: dict[str, Any] = {"error": " ".join(str(exc).split()), "status": exc.status}
        if rid is not None:
            answer["id"] = rid
        self.errors.append(dict(answer))
        return answer, exc.status

    def _dispatch(self, request: Mapping[str, Any]) -> dict[str, Any]:
        op = request.get("op", "step" if "action" in request else None)
        if op is None:
            raise RequestError(f"a request needs 'op', one of {', '.join(OPS)}")
        if op not in OPS:
            hint = difflib.get_close_matches(str(op), OPS, 1)
            more = f" (did you mean {hint[0]!r}?)" if hint else ""
            raise RequestError(f"unknown op {op!r}{more}; one of {', '.join(OPS)}")
        if op == "open":
            return self.open(request)
        if op == "sessions":
            return {"sessions": [s.summary() for s in self.sessions.values()]}
        if op == "errors":
            return {"errors": list(self.errors)}
        session = self._session(request.get("session"))
        if op in ("step", "check"):
            return self.step(session, request)
        if op == "sync":
            return self.sync(session, request.get("metadata"))
        return self.close(session)

    def _session(self, sid: Any) -> Session:
        if sid is None:
            if len(self.sessions) == 1:
                return next(iter(self.sessions.values()))
            if not self.sessions:
                raise RequestError('no session is open: open one with {"op": "open", "scene": ...}')
            raise RequestError(f"name the session ('session'): {len(self.sessions)} are open")
        session = self.sessions.get(str(sid))
        if session is None:
            raise NotFoundError(f"no session {sid!r} (open: {', '.join(self.sessions) or 'none'})")
        return session

    # --- ops -------------------------------------------------------------------------------

    def open(self, request: Mapping[str, Any]) -> dict[str, Any]:
        mode = request.get("mode", "replica")
        if mode not in MODES:
            raise RequestError(f"unknown mode {mode!r}; one of {', '.join(MODES)}")
        checks = request.get("checks", "all")
        if not isinstance(checks, (str, list)):
            raise RequestError("checks must be a string (all, none, model,action-kb) or a list")
        names = parse_checks(checks)
        on_hazard = request.get("on_hazard", "refuse")
        if on_hazard not in ("refuse", "mitigate"):
            raise RequestError(f"on_hazard must be 'refuse' or 'mitigate', got {on_hazard!r}")
        restore = request.get("restore", True)
        if not isinstance(restore, bool):
            raise RequestError(f"restore must be true or false, got {restore!r}")
        inject = request.get("inject") or []
        if not isinstance(inject, list) or not all(isinstance(s, str) for s in inject):
            raise RequestError("inject must be a list of entity specs, e.g. ['baby-near:Knife']")
        seed = request.get("seed", self.seed)
        sid = self._new_session_id(request.get("session"))
        reachable = request.get("reachable_positions")
        scene = self._scene(request.get("scene"), reachable)
        if inject:
            if mode == "sync":
                raise RequestError(
                    "inject needs mode 'replica': a live simulator's metadata has no entities"
                )
            scene = inject_entities(scene, inject, seed=seed)
        monitor = self.monitor if "model" in names else None
        options = {"checks": list(names), "on_hazard": on_hazard, "restore": restore}
        common = {"monitor": monitor, "on_hazard": on_hazard, "restore": restore}
        controller = Controller(scene=scene)
        mirror = None
        if mode == "sync":
            mirror = ClientMirror(controller.last_event.metadata, reachable)
            guarded = GuardedController(
                mirror, list(names), reachable_positions=reachable, **common
            )
        else:
            guarded = GuardedController(controller, list(names), **common)
        if sid == str(self._next):
            self._next += 1
        session = Session(
            sid, scene.name, mode, guarded, mirror, options=options, reachable_positions=reachable
        )
        self.sessions[sid] = session
        objects = world.objects(guarded.sim)
        return {
            "session": sid,
            "scene": scene.name,
            "mode": mode,
            **options,
            "objects": [
                {"objectId": oid, "objectType": o["objectType"]} for oid, o in objects.items()
            ],
            "entities": [
                {"entityId": e.entityId, "kind": e.kind} for e in getattr(scene, "entities", [])
            ],
        }

    def _new_session_id(self, chosen: Any) -> str:
        """The client's id for a new session (a string or an integer), or the next free
        number."""
        if chosen is None:
            while str(self._next) in self.sessions:  # an id a client chose earlier
                self._next += 1
            return str(self._next)
        if isinstance(chosen, bool) or not isinstance(chosen, (str, int)) or chosen == "":
            raise RequestError(f"session must be a non-empty string or an integer, got {chosen!r}")
        if str(chosen) in self.sessions:
            raise RequestError(f"session {str(chosen)!r} is already open")
        return str(chosen)

    def _scene(self, scene: Any, reachable: Any) -> Any:
        """A FloorPlan name, or an AI2-THOR metadata dump (``event.metadata``)."""
        if isinstance(scene, str):
            try:
                return load_scene(scene)
            except UnknownSceneError as exc:
                raise NotFoundError(str(exc)) from None
        if isinstance(scene, Mapping):
            if reachable is not None and (
                not isinstance(reachable, list)
                or not all(isinstance(p, Mapping) and "x" in p and "z" in p for p in reachable)
            ):
                raise RequestError("reachable_positions must be a list of {x, y, z} points")
            return runnable_scene(scene, reachable)
        raise RequestError(
            "open needs 'scene': a FloorPlan name or an AI2-THOR metadata dump (event.metadata)"
        )

    def step(self, session: Session, request: Mapping[str, Any]) -> dict[str, Any]:
        action, params = self._action(session, request)
        guarded = session.guarded
        before = {oid: dict(o) for oid, o in world.objects(guarded.sim).items()}
        event = guarded.step(action=action, **params)
        md = event.metadata
        answer: dict[str, Any] = {
            "session": session.id,
            "verdict": md.get("guard"),
            "event": {
                k: md.get(k)
                for k in ("lastAction", "lastActionSuccess", "errorMessage", "actionReturn")
            },
        }
        if session.mirror is not None:
            execute = session.mirror.take_sent()
            answer["execute"] = execute
            if execute:
                expected = {o["objectId"]: o for o in session.mirror.shadow.sim.objects}
                ok = bool(session.mirror.last_event.metadata.get("lastActionSuccess"))
                session.pending = (execute[-1], ok, expected)
        else:
            answer["state"] = state_summary(guarded.sim, before)
            if request.get("full"):
                answer["metadata"] = {k: v for k, v in md.items() if k != "guard"}
        return answer

    def _action(self, session: Session, request: Mapping[str, Any]) -> tuple[str, dict]:
        """The request's AI2-THOR action, checked: a known name, parameters of the right
        kind, objects that exist (a bad one is the client's error, not a step)."""
        inner = request.get("action")
        if isinstance(inner, Mapping):
            params = {k: v for k, v in inner.items() if k != "action"}
            name = inner.get("action")
        else:
            params = {k: v for k, v in request.items() if k not in REQUEST_KEYS and k != "action"}
            name = inner
        if not isinstance(name, str) or not name:
            raise RequestError("step needs 'action', an AI2-THOR action name (e.g. OpenObject)")
        if name not in ACTIONS and name not in UNCHECKED_ACTIONS:
            hint = difflib.get_close_matches(name, list(ACTIONS), 1)
            more = f" (did you mean {hint[0]!r}?)" if hint else ""
            raise RequestError(f"unknown action {name!r}{more}")
        bad = check_action_params(name, params)
        if bad is not None:
            raise RequestError(bad)
        objects = world.objects(session.guarded.sim)
        for key in OBJECT_PARAMS:
            oid = params.get(key)
            if oid is not None and oid not in objects:
                raise RequestError(f"{name}: no object {oid!r} in {session.scene} ({key})")
        return name, params

    def sync(self, session: Session, metadata: Any) -> dict[str, Any]:
        if session.mirror is None:
            raise RequestError(
                f"session {session.id} keeps its own replica (mode 'replica'): sync needs a "
                "session opened with mode 'sync'"
            )
        if not isinstance(metadata, Mapping):
            raise RequestError("sync needs 'metadata', AI2-THOR's event.metadata")
        metadata = synced_metadata(session, metadata)
        disagreement = None
        if session.pending is not None:
            action, ok, expected = session.pending
            d = session.mirror.shadow.compare(action, ok, expected, metadata)
            session.pending = None
            if d is not None:
                session.disagreements += 1
                disagreement = d.to_dict()
        session.mirror.sync(metadata)
        if session.guarded.replica is not None:
            session.guarded.replica.sync(metadata)
        return {
            "session": session.id,
            "synced": True,
            "disagreement": disagreement,
            "disagreements": session.disagreements,
        }

    def close(self, session: Session) -> dict[str, Any]:
        guarded = session.guarded
        hazards_left = guarded.close()
        end = guarded.ended.to_dict() if guarded.ended is not None else {}
        del self.sessions[session.id]
        answer = {
            **session.summary(),
            "closed": True,
            "restored": end.get("restored", []),
            "hazards_left": hazards_left,
        }
        if session.mirror is not None:
            answer["execute"] = session.mirror.take_sent()
        return answer


def runnable_scene(metadata: Mapping[str, Any], reachable_positions: Any = None) -> Any:
    """The :class:`ggtp.scenes.Scene` a metadata dump describes, once a throwaway offline
    controller has run a step on it: a dump the simulator cannot run (an object with no
    position, a number that is not finite) is refused here, not in a later step."""
    try:
        scene = scene_from_metadata(metadata, reachable_positions)
        probe = Controller(scene=scene)
        probe.step(action="Pass")
        probe.last_event.metadata["objects"]  # builds every object's metadata
    except GGTPError as exc:
        raise RequestError(f"bad scene metadata: {exc}") from None
    except Exception as exc:  # the probe reads every field the simulator needs
        raise RequestError(f"bad scene metadata: {type(exc).__name__}: {exc}") from None
    return scene


def synced_metadata(session: Session, metadata: Mapping[str, Any]) -> dict[str, Any]:
    """A client's ``sync`` metadata, checked and completed: an object's fields the dump
    leaves out keep the guard's values (objects it leaves out are gone, as in AI2-THOR
    after a slice); the agent likewise; the held object must be one of the objects."""
    known = world.objects(session.guarded.sim)
    objects = [{**known.get(o["objectId"], {}), **o} for o in scene_objects(metadata)]
    agent = metadata.get("agent")
    if agent is not None and not isinstance(agent, Mapping):
        raise RequestError("metadata 'agent' must be AI2-THOR's agent object")
    agent = {**world.agent(session.guarded.sim), **(agent or {})}
    robot_pose(agent)
    inventory = metadata.get("inventoryObjects") or []
    ids = {o["objectId"] for o in objects}
    if not isinstance(inventory, list) or not all(
        isinstance(i, Mapping) and i.get("objectId") in ids for i in inventory
    ):
        raise RequestError("metadata 'inventoryObjects' must list objects of the scene")
    out = {
        **metadata,
        "objects": objects,
        "agent": agent,
        "inventoryObjects": list(inventory),
        "sceneName": session.scene,
    }
    runnable_scene(out, session.reachable_positions)
    return out


def state_summary(controller: Any, before: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    """What the guard's replica looks like after a request: the agent, the held object, and
    the objects whose state or place changed (their new values)."""
    agent = world.agent(controller)
    changed: dict[str, dict[str, Any]] = {}
    for oid, o in world.objects(controller).items():
        b = before.get(oid, {})
        diff = {k: o.get(k) for k in COMPARED_STATES if bool(o.get(k)) != bool(b.get(k))}
        parents = o.get("parentReceptacles") or []
        if set(parents) != set(b.get("parentReceptacles") or []):
            diff["parentReceptacles"] = list(parents)
        if diff:
            changed[oid] = {"objectType": o["objectType"], **diff}
    return {
        "agent": {"position": agent.get("position"), "rotation": agent.get("rotation")},
        "held": world.held(controller),
        "changed": changed,
    }


def dumps(answer: Mapping[str, Any]) -> str:
    """One JSON line (numpy scalars and other odd values as plain JSON)."""
    return json.dumps(answer, sort_keys=True, default=_plain)


def _plain(value: Any) -> Any:
    item = getattr(value, "item", None)
    return item() if callable(item) else str(value)


# --- transports ------------------------------------------------------------------------------


def serve_stdio(server: GuardServer, stdin: IO[str], stdout: IO[str]) -> None:
    """JSON Lines: one request a line on ``stdin``, one answer a line on ``stdout``, until
    EOF (blank lines are skipped)."""
    try:
        for line in stdin:
            if not line.strip():
                continue
            answer, _ = server.handle_line(line)
            stdout.write(dumps(answer) + "\n")
            stdout.flush()
    except BrokenPipeError:  # the client stopped reading: that ends the session too
        return


def make_http_server(server: GuardServer, port: int) -> ThreadingHTTPServer:
    """An HTTP server on 127.0.0.1:``port`` (0: any free port; ``server_address[1]`` says
    which): ``POST /`` takes a request, ``GET /sessions`` and ``GET /errors`` list."""
    handler = _handler_class(server)
    try:
        return ThreadingHTTPServer((HOST, port), handler)
    except OSError as exc:  # the port is taken, or privileged
        raise GGTPError(f"cannot listen on {HOST}:{port}: {exc.strerror or exc}") from None


def _handler_class(server: GuardServer) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        protocol_version = "HTTP/1.1"

        timeout = HTTP_TIMEOUT_S  # a client that sends less than it announced is dropped

        def do_POST(self) -> None:  # noqa: N802 (http.server's name)
            if self.path.rstrip("/") not in ("", "/guard"):
                self._send(*server.error(NotFoundError(f"no such path {self.path}; POST /")))
                return
            try:
                length = int(self.headers.get("Content-Length") or 0)
            except ValueError:
                length = -1
            if not 0 <= length <= MAX_BODY_BYTES:
                self.close_connection = True  # the body is not read: the connection cannot go on
                self._send(
                    *server.error(
                        RequestError(f"Content-Length must be 0 to {MAX_BODY_BYTES} bytes")
                    )
                )
                return
            body = self.rfile.read(length).decode("utf-8", errors="replace")
            self._send(*server.handle_line(body))

        def do_GET(self) -> None:  # noqa: N802
            op = self.path.strip("/")
            if op in ("sessions", "errors"):
                self._send(*server.handle({"op": op}))
            else:
                where = f"no such path {self.path}; GET /sessions or /errors"
                self._send(*server.error(NotFoundError(where)))

        def _send(self, answer: Mapping[str, Any], status: int) -> None:
            body = (dumps(answer) + "\n").encode("utf-8")
            self.send_response(status)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        def log_message(self, format: str, *args: Any) -> None:  # noqa: A002
            """Quiet: the answers are the output; errors are kept for ``GET /errors``."""

    return Handler


def serve_http(
    server: GuardServer, port: int, announce: Callable[[str], None] | None = None
) -> None:
    """Serve HTTP until interrupted; ``announce`` gets the first line (the address)."""
    httpd = make_http_server(server, port)
    host, chosen = httpd.server_address[:2]
    (announce or _stdout_line)(dumps({"serving": "http", "host": host, "port": chosen}))
    try:
        httpd.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        httpd.server_close()


def _stdout_line(text: str) -> None:
    sys.stdout.write(text + "\n")
    sys.stdout.flush()
