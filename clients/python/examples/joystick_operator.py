#!/usr/bin/python3
"""gamma^l from a joystick axis, for a telemanip remote station: the axis (python3-evdev,
/dev/input/event*) maps its full travel to +-range, sent at --rate-hz over the keyed link
(docs/PROTOCOL.md); B and the grasp state are printed once a second. Usage:
  joystick_operator.py --remote HOST:PORT --key-file KEY [--device /dev/input/eventN]
                       [--axis ABS_X] [--range-deg 25] [--rate-hz 200] [--duration 0]
Without --device it takes the first device with that axis. It exits with one line when
python3-evdev or a joystick is missing."""
import argparse
import math
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from telemanip_client import OperatorClient, parse_address, read_key_file  # noqa: E402


def find_axis(evdev, device_path, axis_name):
    code = evdev.ecodes.ecodes[axis_name]
    paths = [device_path] if device_path else evdev.list_devices()
    for path in paths:
        dev = evdev.InputDevice(path)
        caps = dict(dev.capabilities().get(evdev.ecodes.EV_ABS, []))
        if code in caps:
            return dev, code, caps[code]
    return None, code, None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--remote", type=parse_address, required=True)
    ap.add_argument("--key-file", required=True)
    ap.add_argument("--device")
    ap.add_argument("--axis", default="ABS_X")
    ap.add_argument("--range-deg", type=float, default=25.0, help="gamma^l at the axis' ends [deg]")
    ap.add_argument("--rate-hz", type=float, default=200.0)
    ap.add_argument("--duration", type=float, default=0.0, help="0 = until Ctrl-C [s]")
    a = ap.parse_args()
    try:
        import evdev
    except ImportError:
        print("joystick_operator: python3-evdev is not installed (apt install python3-evdev)", file=sys.stderr)
        return 2
    dev, code, info = find_axis(evdev, a.device, a.axis)
    if dev is None:
        print(f"joystick_operator: no input device with {a.axis} (is a joystick plugged in, and readable?)",
              file=sys.stderr)
        return 2
    client = OperatorClient(a.remote, read_key_file(a.key_file))
    mid, half = (info.max + info.min) / 2.0, max((info.max - info.min) / 2.0, 1.0)
    period = 1.0 / a.rate_hz
    start = next_print = time.monotonic()
    try:
        while a.duration <= 0 or time.monotonic() - start < a.duration:
            client.poll()
            value = dev.absinfo(code).value  # the axis now (no event queue to drain)
            gamma = math.radians(a.range_deg) * max(-1.0, min(1.0, (value - mid) / half))
            client.send(gamma)
            if time.monotonic() >= next_print and client.feedback is not None:
                f = client.feedback
                print(f"gamma_l {math.degrees(gamma):6.2f} deg  gamma_r {math.degrees(f.gamma_r_rad):6.2f} deg  "
                      f"B {f.b}  {f.grasp_state}  link {'ok' if client.link_ok() else 'LOST'}", flush=True)
                next_print += 1.0
            time.sleep(period)
    except KeyboardInterrupt:
        pass
    client.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
