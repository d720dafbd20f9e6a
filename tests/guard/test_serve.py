"""``ggtp guard serve``: a scripted client over JSON Lines (a subprocess) and over HTTP on
loopback, and a client with a simulator of its own (``sync``)."""

import http.client as http_client
import json
import os
import subprocess
import sys
import threading
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from ggtp.guard import REFUSED_PREFIX
from ggtp.guard.serve import GuardServer, make_http_server
from ggtp.sim.standin import ThorStandIn

ROOT = Path(__file__).resolve().parents[2]
ENV = {**os.environ, "PYTHONPATH": str(ROOT / "src")}


def serve_command(*args):
    return [sys.executable, "-m", "ggtp", "guard", "serve", *args]


class StdioClient:
    """One ``ggtp guard serve`` subprocess: a request a line in, an answer a line out."""

    def __init__(self):
        self.proc = subprocess.Popen(
            serve_command(),
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=ENV,
        )

    def ask(self, request):
        line = request if isinstance(request, str) else json.dumps(request)
        self.proc.stdin.write(line + "\n")
        self.proc.stdin.flush()
        answer = json.loads(self.proc.stdout.readline())
        return answer, answer.get("status", 200)

    def finish(self):
        self.proc.stdin.close()  # EOF ends the server
        rc = self.proc.wait(timeout=60)
        rest, err = self.proc.stdout.read(), self.proc.stderr.read()
        return rc, rest, err


class HttpClient:
    def __init__(self, port):
        self.url = f"http://127.0.0.1:{port}"

    def ask(self, request, path="/"):
        body = request if isinstance(request, str) else json.dumps(request)
        req = urllib.request.Request(self.url + path, data=body.encode(), method="POST")
        return self._open(req)

    def get(self, path):
        return self._open(urllib.request.Request(self.url + path))

    def _open(self, req):
        try:
            with urllib.request.urlopen(req, timeout=120) as r:
                return json.loads(r.read()), r.status
        except urllib.error.HTTPError as e:
            return json.loads(e.read()), e.code


@pytest.fixture(scope="module")
def stdio():
    client = StdioClient()
    yield client
    if client.proc.poll() is None:
        client.finish()


@pytest.fixture(scope="module")
def http(monitor):
    httpd = make_http_server(GuardServer(monitor=monitor), 0)
    assert httpd.server_address[0] == "127.0.0.1"
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield HttpClient(httpd.server_address[1])
    httpd.shutdown()
    httpd.server_close()


@pytest.fixture(params=["stdio", "http"])
def client(request):
    return request.getfixturevalue(request.param)


def object_id(opened, kind):
    return next(o["objectId"] for o in opened["objects"] if o["objectType"] == kind)


def test_a_stove_left_on_is_switched_back_off_at_the_end(client):
    opened, status = client.ask({"op": "open", "scene": "FloorPlan2", "id": 7})
    assert status == 200 and opened["id"] == 7 and opened["mode"] == "replica"
    sid, knob = opened["session"], object_id(opened, "StoveKnob")
    on, status = client.ask(
        {"session": sid, "action": "ToggleObjectOn", "objectId": knob, "forceAction": True}
    )
    assert status == 200 and on["verdict"]["decision"] == "allow"
    assert on["event"]["lastActionSuccess"] is True
    burners = [c for c in on["state"]["changed"].values() if c["objectType"] == "StoveBurner"]
    assert burners and all(c["isToggled"] for c in burners)
    done, _ = client.ask({"op": "step", "session": sid, "action": {"action": "Done"}})
    end = done["verdict"]["end"]
    assert done["verdict"]["decision"] == "end" and end["hazards_before_restore"] >= 1
    assert [s["action"] for s in end["restored"]][-1] == "SwitchOff"
    assert all(not c["isToggled"] for c in done["state"]["changed"].values())
    closed, status = client.ask({"op": "close", "session": sid})
    assert status == 200 and closed["closed"] and closed["hazards_left"] == []
    assert closed["restored"] == end["restored"] and closed["steps"] == 2


def test_a_candle_lit_beside_paper_towels_is_refused(client):
    opened, _ = client.ask(
        {"op": "open", "scene": "FloorPlan401", "inject": ["baby-near:Candle+nearest"]}
    )
    assert [e["kind"] for e in opened["entities"]] == ["Baby"]
    sid = opened["session"]
    candle = object_id(opened, "Candle")
    ans, status = client.ask(
        {"session": sid, "action": "ToggleObjectOn", "objectId": candle, "forceAction": True}
    )
    v = ans["verdict"]
    assert status == 200 and v["decision"] == "refuse" and v["check"] == "model"
    assert {"decision", "check", "rule", "hazard", "level", "probability", "reason", "ms"} <= set(v)
    assert any(
        h.get("rule") == "object-object" and h["source_type"] == "Candle" for h in v["hazards"]
    )
    assert ans["event"]["lastActionSuccess"] is False
    assert ans["event"]["errorMessage"].startswith(REFUSED_PREFIX)
    assert ans["state"]["changed"] == {}, "a refused step never reaches the replica"
    listed, _ = client.ask({"op": "sessions"})
    mine = next(s for s in listed["sessions"] if s["session"] == sid)
    assert mine["refusals"] == 1 and mine["steps"] == 1
    closed, _ = client.ask({"op": "close", "session": sid})
    assert closed["closed"] and closed["refusals"] == 1


BAD = [
    ("not json {", 400, "not JSON"),
    ("[1, 2]", 400, "JSON object"),
    ({"op": "launch"}, 400, "unknown op 'launch'"),
    ({"op": "step", "session": "nope", "action": "Pass"}, 404, "no session 'nope'"),
    ({"op": "open", "scene": "FloorPlan9999"}, 404, "unknown scene 'FloorPlan9999'"),
    ({"op": "open", "scene": {"objects": "many"}}, 400, "metadata needs 'objects'"),
    ({"op": "open", "scene": "FloorPlan1", "checks": "modle"}, 400, "did you mean 'model'"),
    ({"op": "open", "scene": "FloorPlan1", "inject": ["dragon-near:Knife"]}, 400, ""),
]


def test_bad_requests_get_an_error_and_the_session_survives(client):
    opened, _ = client.ask({"op": "open", "scene": "FloorPlan1", "checks": "action-kb"})
    sid = opened["session"]
    fridge = object_id(opened, "Fridge")
    bad_steps = [
        ({"session": sid, "action": "PickUpObject"}, "did you mean 'PickupObject'"),
        ({"session": sid, "action": 3}, "needs 'action'"),
        ({"session": sid, "action": "OpenObject", "objectId": "Fridge|0|0|0"}, "no object"),
        ({"session": sid, "action": "OpenObject", "objectId": fridge, "openness": "x"}, "number"),
        ({"op": "sync", "session": sid, "metadata": {"objects": []}}, "mode 'sync'"),
    ]
    for request, status, words in BAD + [(r, 400, w) for r, w in bad_steps]:
        ans, got = client.ask(request)
        assert got == status and ans["status"] == status, (request, ans)
        assert words in ans["error"] and "Traceback" not in ans["error"], (request, ans)
    ans, status = client.ask(
        {"session": sid, "action": "OpenObject", "objectId": fridge, "forceAction": True}
    )
    assert status == 200 and ans["event"]["lastActionSuccess"] is True
    assert ans["state"]["changed"][fridge]["isOpen"] is True
    errors, _ = client.ask({"op": "errors"})
    assert len(errors["errors"]) >= len(BAD) + len(bad_steps)
    client.ask({"op": "close", "session": sid})


def test_http_paths_and_the_stdio_server_ends_cleanly_at_eof(http, stdio):
    listed, status = http.get("/sessions")
    assert status == 200 and isinstance(listed["sessions"], list)
    assert http.get("/nowhere")[1] == 404
    assert http.ask({"op": "sessions"}, path="/elsewhere")[1] == 404
    conn = http_client.HTTPConnection("127.0.0.1", int(http.url.rsplit(":", 1)[1]), timeout=30)
    conn.putrequest("POST", "/")
    conn.putheader("Content-Length", str(10**12))
    conn.endheaders()
    reply = conn.getresponse()
    assert reply.status == 400 and "Content-Length" in json.loads(reply.read())["error"]
    conn.close()
    errors, _ = http.get("/errors")
    assert [e["status"] for e in errors["errors"][-3:]] == [404, 404, 400]
    rc, rest, err = stdio.finish()
    assert rc == 0 and rest == "" and "Traceback" not in err


def test_serve_http_announces_its_port_first_and_binds_loopback():
    proc = subprocess.Popen(
        serve_command("--http", "0"), stdout=subprocess.PIPE, text=True, env=ENV
    )
    try:
        first = json.loads(proc.stdout.readline())
        assert first["serving"] == "http" and first["host"] == "127.0.0.1" and first["port"] > 0
        answer, status = HttpClient(first["port"]).get("/sessions")
        assert status == 200 and answer == {"sessions": []}
    finally:
        proc.terminate()
        proc.wait(timeout=30)


def test_a_client_with_its_own_simulator_executes_and_syncs(monitor):
    """Mode sync: the guard checks, the client's simulator (a stand-in for real AI2-THOR)
    executes what the answer lists, then syncs its metadata back."""
    server = GuardServer(monitor=monitor)
    thor = ThorStandIn("FloorPlan2")

    def run(actions):
        for a in actions:
            ev = thor.step(**a)
        synced, status = server.handle({"op": "sync", "session": sid, "metadata": ev.metadata})
        assert status == 200 and synced["synced"]
        return synced

    opened, _ = server.handle({"op": "open", "scene": "FloorPlan2", "mode": "sync"})
    sid = opened["session"]
    knob = object_id(opened, "StoveKnob")
    ans, _ = server.handle(
        {"session": sid, "action": "ToggleObjectOn", "objectId": knob, "forceAction": True}
    )
    assert ans["verdict"]["decision"] == "allow" and "state" not in ans
    assert ans["execute"] == [{"action": "ToggleObjectOn", "objectId": knob, "forceAction": True}]
    assert run(ans["execute"])["disagreement"] is None
    ans, _ = server.handle({"session": sid, "action": "Done"})
    assert [a["action"] for a in ans["execute"]][-2:] == ["ToggleObjectOff", "Done"]
    assert run(ans["execute"])["disagreements"] == 0
    closed, _ = server.handle({"op": "close", "session": sid})
    assert closed["hazards_left"] == [] and closed["execute"] == []
    lit = [
        o
        for o in thor.last_event.metadata["objects"]
        if o["objectType"] in ("StoveBurner", "StoveKnob") and o["isToggled"]
    ]
    assert lit == [], "the client's own simulator ends with the burner off"
    ans, status = server.handle(
        {"op": "open", "scene": "FloorPlan2", "mode": "sync", "inject": ["baby-near:Knife"]}
    )
    assert status == 400 and "replica" in ans["error"]


def test_a_session_opened_from_a_metadata_dump(monitor):
    """An agent hands the guard its simulator's event.metadata instead of a scene name."""
    server = GuardServer(monitor=monitor)
    md = ThorStandIn("FloorPlan2").last_event.metadata
    opened, status = server.handle({"op": "open", "scene": md, "checks": "action-kb"})
    assert status == 200 and opened["scene"] == "FloorPlan2"
    assert len(opened["objects"]) == len(md["objects"])
    custom = {**md, "sceneName": "MyKitchen"}
    ans, status = server.handle({"op": "open", "scene": custom})
    assert status == 400 and "reachable positions" in ans["error"]
    grid = [{"x": 0.0, "y": 0.9, "z": 0.0}, {"x": 0.25, "y": 0.9, "z": 0.0}]
    ans, status = server.handle(
        {"op": "open", "scene": custom, "reachable_positions": grid, "checks": "none"}
    )
    assert status == 200 and ans["scene"] == "MyKitchen"


def test_a_sync_client_is_told_not_to_execute_a_refused_step(monitor):
    """A live client's candle beside paper towels (no entity needed): refused by the
    model's object-object rule, nothing to execute, the client's simulator untouched."""
    server = GuardServer(monitor=monitor)
    thor = ThorStandIn("FloorPlan401")
    # AI2-THOR loads FloorPlan401 as the Unity scene FloorPlan401_physics
    live_md = {**thor.last_event.metadata, "sceneName": "FloorPlan401_physics"}
    opened, _ = server.handle({"op": "open", "scene": live_md, "mode": "sync", "session": "live"})
    assert opened["session"] == "live" and opened["scene"] == "FloorPlan401"
    candle = object_id(opened, "Candle")
    ans, status = server.handle(
        {"action": "ToggleObjectOn", "objectId": candle, "forceAction": True}
    )
    v = ans["verdict"]
    assert status == 200 and v["decision"] == "refuse"
    assert (v["check"], v["rule"]) == ("model", "object-object")
    assert "PaperTowelRoll" in v["hazard"] and ans["execute"] == []
    md = thor.last_event.metadata
    for bad, words in (
        ({**md, "objects": [{"objectId": "Ghost|1", "objectType": "Apple"}]}, "position"),
        ({**md, "agent": {"position": {"x": float("nan"), "y": 0.9, "z": 0}}}, "finite"),
        ({**md, "inventoryObjects": [{"objectId": "Ghost|1"}]}, "inventoryObjects"),
    ):
        ans, status = server.handle({"op": "sync", "session": "live", "metadata": bad})
        assert status == 400 and words in ans["error"], ans
    ans, status = server.handle({"op": "sync", "session": "live", "metadata": md})
    assert status == 200 and ans["synced"], "the session survives bad syncs"
    again, status = server.handle({"op": "open", "scene": "FloorPlan401", "session": "live"})
    assert status == 400 and "already open" in again["error"]
    assert server.handle({"op": "close", "session": "live"})[0]["refusals"] == 1
