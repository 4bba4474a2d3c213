"""The rotor inherits the bearing's notch Params but its kernel has no notch: switching it on is
refused with one line (exit 2), never silently ignored."""

import subprocess
import sys


def test_rotor_refuses_the_notch_it_does_not_run():
    out = subprocess.run([sys.executable, "-m", "maglev_core", "simulate", "xu2017-rotor",
                          "--set", "enable_notch=true", "--duration", "0.01"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "notch" in lines[0] and "Traceback" not in out.stderr
