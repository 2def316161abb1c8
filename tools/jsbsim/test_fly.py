"""The README's path for a JSBSim aircraft, end to end, as a user runs it (issue 8):

    python3 tools/jsbsim/linearize.py --aircraft c172x --speed-kt 100 --altitude-ft 5000 --dt 0.02 -o c172.json
    convo build c172.json -o c172.set
    convo fly --set c172.set --duration 3 --headless --output fgfs://127.0.0.1:PORT

and the FlightGear native FDM packets (net_fdm.hxx version 24, 408 bytes, big-endian) that
convo sends are decoded here by the header's layout and compared with the trim JSBSim
itself reports (a neutral input holds the aircraft at its trim): the altitude is
5000 ft (the set's `h`, which flies as -down), the true airspeed 100 kt (body speed
sqrt(u^2 + v^2 + w^2) of JSBSim's trimmed velocities), the attitude JSBSim's trimmed
phi and theta, climb rate about 0. The build's warnings come as one summary line.

Needs the convo binary: CONVO_BIN=/path/to/convo (ci.sh builds it and sets it); without
CONVO_BIN the test is skipped.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import socket
import struct
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
FT = 0.3048
KT = 1852.0 / 3600.0  # m/s per knot


def decode(packet: bytes) -> dict[str, float]:
    """The fields of net_fdm.hxx v24 this test reads, by the header's offsets."""
    version, = struct.unpack_from(">I", packet, 0)
    lon, lat, alt = struct.unpack_from(">3d", packet, 8)
    phi, theta, psi, alpha, beta, phidot, thetadot, psidot, vcas, climb = struct.unpack_from(">10f", packet, 36)
    return dict(version=version, lon=lon, lat=lat, alt=alt, phi=phi, theta=theta, psi=psi,
                alpha=alpha, beta=beta, phidot=phidot, thetadot=thetadot, psidot=psidot,
                vcas=vcas, climb=climb)


@unittest.skipUnless(os.environ.get("CONVO_BIN"), "set CONVO_BIN to the convo binary (ci.sh does)")
class ReadmePath(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.convo = os.environ["CONVO_BIN"]
        if not os.access(cls.convo, os.X_OK):
            raise RuntimeError(f"CONVO_BIN={cls.convo} is not an executable convo binary; "
                               "build it with `cargo build -p convo-cli`")
        cls.tmp = tempfile.mkdtemp(prefix="convo-jsbsim-fly-")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def run_tool(self, cmd: list[str], what: str) -> subprocess.CompletedProcess:
        proc = subprocess.run(cmd, capture_output=True, text=True, cwd=self.tmp, timeout=300)
        self.assertEqual(proc.returncode, 0, f"{what} failed (exit {proc.returncode}): "
                         f"{' '.join(cmd)}\n{proc.stderr[-3000:]}")
        return proc

    def test_a_jsbsim_set_builds_flies_and_reaches_flightgear_at_its_trim(self):
        self.run_tool([sys.executable, os.path.join(HERE, "linearize.py"), "--aircraft", "c172x",
                       "--speed-kt", "100", "--altitude-ft", "5000", "--dt", "0.02", "-o", "c172.json"],
                      "linearize.py")
        with open(os.path.join(self.tmp, "c172.json")) as f:
            trim = {o["name"]: o["trim"] for o in json.load(f)["outputs"]}
        build = self.run_tool([self.convo, "build", "c172.json", "-o", "c172.set"], "convo build")
        # The slow modes (phugoid, spiral, heading, altitude) are held exactly in a modal tail:
        # nothing is cut or snapped, so no warning; the summary line says what the tail holds.
        warnings = [l for l in build.stderr.splitlines() if l.startswith("warning:")]
        self.assertEqual(warnings, [], "an exact build warns of nothing:\n" + build.stderr)
        self.assertIn("modal tail:", build.stderr)
        # FIR kernels alone (--tail none) cut the slow tails: one summary line of warnings.
        fir = self.run_tool([self.convo, "build", "c172.json", "--tail", "none", "-o", "c172-fir.set"],
                            "convo build --tail none")
        warnings = [l for l in fir.stderr.splitlines() if l.startswith("warning:")]
        self.assertEqual(len(warnings), 1, "the build's warnings come as one summary line:\n" + fir.stderr)
        self.assertIn("pairs cut", warnings[0])
        self.assertIn("--verbose", warnings[0])

        rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        rx.bind(("127.0.0.1", 0))
        rx.settimeout(0.5)
        port = rx.getsockname()[1]
        try:
            fly = self.run_tool([self.convo, "fly", "--set", "c172.set", "--duration", "3", "--headless",
                                 "--as-fast-as-possible", "--output", f"fgfs://127.0.0.1:{port}"],
                                "convo fly")
            packets = []
            while True:
                try:
                    packets.append(rx.recv(2048))
                except socket.timeout:
                    break
        finally:
            rx.close()
        self.assertIn("role `h`", fly.stderr, "the altitude's note: " + fly.stderr)
        self.assertGreater(len(packets), 100, "3 s at 50 Hz sends 150 packets (loopback may drop a few)")
        self.assertTrue(all(len(p) == 408 for p in packets), "net_fdm v24 is 408 bytes")
        last = decode(packets[-1])
        self.assertEqual(last["version"], 24)
        # The default origin: 37.6 N, 122.7 W, sea level.
        self.assertAlmostEqual(math.degrees(last["lat"]), 37.6, delta=0.05)
        self.assertAlmostEqual(math.degrees(last["lon"]), -122.7, delta=0.05)
        self.assertAlmostEqual(last["alt"], trim["h"] * FT, delta=1.0, msg="5000 ft above the sea")
        speed_ms = math.sqrt(trim["u"] ** 2 + trim["v"] ** 2 + trim["w"] ** 2) * FT
        self.assertAlmostEqual(speed_ms / KT, 100.0, delta=0.01, msg="JSBSim trimmed at 100 kt TAS")
        self.assertAlmostEqual(last["vcas"], 100.0, delta=0.1)
        self.assertAlmostEqual(last["phi"], trim["phi"], delta=1e-4)
        self.assertAlmostEqual(last["theta"], trim["theta"], delta=1e-4)
        self.assertAlmostEqual(last["climb"], 0.0, delta=1.0, msg="trimmed level flight (ft/s)")


if __name__ == "__main__":
    unittest.main()
