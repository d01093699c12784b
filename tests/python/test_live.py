"""The live client over real Cyclone DDS with a real dualposed: a Python PoseSubscriber gets every
pose of a `dualpose send` stream exactly as `dualpose integrate` computes it; TwistPublisher and
set_pose reach the service; waits release the GIL and stop on Ctrl-C.

Runs inside the test namespace only (bash tools/netns.sh ...: loopback, nothing leaves the machine);
elsewhere every test skips. DDS domain 146 (tests/integration uses 20 and up, recovery 160 and up).
"""

import json
import os
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

from conftest import CLI, REPO, SERVICE, flat, run_cli

DOMAIN = 146

if os.environ.get("DUALPOSE_IN_NETNS") != "1":
    pytest.skip("talks DDS: run inside `bash tools/netns.sh ctest ...`", allow_module_level=True)
if not SERVICE.exists() or not CLI.exists():
    pytest.skip("dualposed and dualpose are not built", allow_module_level=True)
os.environ["CYCLONEDDS_URI"] = "file://" + str(REPO / "deploy" / "cyclonedds-loopback.xml")

import dualpose  # noqa: E402  (after CYCLONEDDS_URI: the participants read it)


@pytest.fixture(scope="module")
def service(tmp_path_factory):
    log = tmp_path_factory.mktemp("dualposed") / "dualposed.log"
    with open(log, "w") as err:
        process = subprocess.Popen([str(SERVICE), "--domain", str(DOMAIN)], stdin=subprocess.DEVNULL,
                                   stdout=err, stderr=err)
    yield process
    process.send_signal(signal.SIGINT)
    assert process.wait(timeout=30) == 0, log.read_text()


def samples(body, frame, count, phase):
    return [{"body": body, "stamp_ns": 1_000_000_000 + k * 2_000_000, "seq": k + 1, "frame": frame,
             "twist": {"primal": [0.5 * np.sin(0.05 * k + phase), 0.3, 1.0], "dual": [0.2, -0.4 * np.cos(0.03 * k), 0.1]}}
            for k in range(count)]


def collect(subscriber, last_seq, timeout=30.0):
    """Every (body, stamp_ns, seq, array) until each body of `last_seq` has reached its last seq."""
    got, deadline = [], time.monotonic() + timeout
    while time.monotonic() < deadline:
        got += subscriber.take(timeout=0.5)
        seen = {}
        for body, _, seq, _ in got:
            seen[body] = max(seen.get(body, 0), seq)
        if all(seen.get(body, 0) >= seq for body, seq in last_seq.items()):
            return got
    raise AssertionError(f"timed out; got {len(got)} poses")


def until_the_service_sends_to(subscriber, publisher, timeout=20.0):
    """Twists of a warm-up body, a new stamp each, until one's pose reaches `subscriber`.

    The reader seeing the service's pose writer (wait_for_writers) does not mean that writer has
    matched the reader yet; a pose it writes before then reaches the reader only as its latest pose
    (transient-local, keep-last 1), so the first poses of a body can be missed. A pose received
    shows both sides matched. The warm-up body is not in any test's expected lines.
    """
    deadline = time.monotonic() + timeout
    k = 0
    while time.monotonic() < deadline:
        k += 1
        publisher.send("warm-up", 1_000_000_000 + k * 1_000_000, k, "space", [0.0, 0.0, 0.1, 0.0, 0.0, 0.0])
        if any(body == "warm-up" for body, _, _, _ in subscriber.take(timeout=0.2)):
            return
    raise AssertionError("no pose of the warm-up body within the timeout")


def check_every_pose(got, expected, form):
    by_key = {(line["body"], line["seq"]): line for line in expected}
    bodies = {line["body"] for line in expected}
    received = set()
    for body, stamp, seq, value in got:
        if body not in bodies:
            continue  # another test's body: its latest pose comes to every new reader (transient-local)
        line = by_key[(body, seq)]
        assert stamp == line["stamp_ns"]
        assert np.array_equal(value, flat(form, line[form])), (body, seq, value, line[form])
        received.add((body, seq))
    assert received == set(by_key), f"missing poses: {sorted(set(by_key) - received)[:5]}"


def test_a_subscriber_gets_every_pose_of_dualpose_send_exactly(service, tmp_path):
    dq_sub = dualpose.PoseSubscriber(domain=DOMAIN)
    matrix_sub = dualpose.PoseSubscriber("matrix", domain=DOMAIN)
    assert dq_sub.wait_for_writers(1, timeout=20) and matrix_sub.wait_for_writers(1, timeout=20)
    lines = samples("sent-a", "space", 120, 0.0) + samples("sent-b", "body", 120, 1.0)
    lines.sort(key=lambda line: line["stamp_ns"])
    path = tmp_path / "twists.jsonl"
    path.write_text("".join(json.dumps(line) + "\n" for line in lines))
    with open(path) as stdin:
        sent = subprocess.run([str(CLI), "send", "--domain", str(DOMAIN), "--wait-readers", "1", "--rate", "400",
                               "--quiet"], stdin=stdin, capture_output=True, text=True, timeout=60)
    assert sent.returncode == 0, sent.stderr
    expected = run_cli(["integrate", "--to", "dual_quaternion,matrix"], lines, check=True)
    last = {"sent-a": 120, "sent-b": 120}
    check_every_pose(collect(dq_sub, last), expected, "dual_quaternion")
    check_every_pose(collect(matrix_sub, last), expected, "matrix")
    dq_sub.close()
    matrix_sub.close()


def test_twist_publisher_and_set_pose_reach_the_service(service):
    with dualpose.PoseSubscriber("position_quaternion", domain=DOMAIN) as subscriber, \
            dualpose.TwistPublisher(domain=DOMAIN) as publisher:
        assert publisher.wait_for_readers(1, timeout=20) and subscriber.wait_for_writers(1, timeout=20)
        until_the_service_sends_to(subscriber, publisher)
        lines = samples("py", "space", 80, 2.0)
        for line in lines:
            publisher.send(line["body"], line["stamp_ns"], line["seq"], line["frame"],
                           line["twist"]["primal"] + line["twist"]["dual"])
            time.sleep(0.002)
        assert publisher.wait_for_acks(timeout=20)
        expected = dualpose.integrate(lines, to="position_quaternion", errors="raise")
        check_every_pose(collect(subscriber, {"py": 80}), expected, "position_quaternion")

        pose = np.array([1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0])  # a half turn about z at (1, 2, 3)
        dualpose.set_pose("py", pose, form="position_quaternion", stamp_ns=lines[-1]["stamp_ns"] + 1, domain=DOMAIN)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            updates = [u for u in subscriber.take(timeout=0.5) if u[0] == "py"]
            if updates:
                break
        body, stamp, seq, value = updates[-1]
        assert (stamp, seq) == (lines[-1]["stamp_ns"] + 1, 80)
        np.testing.assert_allclose(value, pose, atol=1e-15)
        with pytest.raises(ValueError, match="quaternion norm"):
            dualpose.set_pose("py", np.zeros(8), domain=DOMAIN)
        with pytest.raises(ValueError, match=r"twist\[0\]: not a finite number"):
            publisher.send("py", 0, 1, "space", [np.nan, 0, 0, 0, 0, 0])


def test_waiting_releases_the_gil():
    subscriber = dualpose.PoseSubscriber(domain=DOMAIN, prefix="dualpose_nobody/")
    counts = []

    def spin():
        n, end = 0, time.monotonic() + 0.4
        while time.monotonic() < end:
            n += 1
        counts.append(n)

    thread = threading.Thread(target=spin)
    thread.start()
    assert subscriber.take(timeout=0.5) == []
    thread.join()
    assert counts[0] > 10_000  # the thread ran while take() waited


def test_ctrl_c_stops_a_wait_with_keyboard_interrupt():
    subscriber = dualpose.PoseSubscriber(domain=DOMAIN, prefix="dualpose_nobody/")
    timer = threading.Timer(0.2, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        subscriber.take(timeout=30.0)
    assert time.monotonic() - started < 2.0
    timer.join()
    with pytest.raises(KeyboardInterrupt):
        threading.Timer(0.2, os.kill, (os.getpid(), signal.SIGINT)).start()
        next(iter(subscriber))
