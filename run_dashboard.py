"""Start the Maglev Lab dashboard: ``python run_dashboard.py [--host H] [--port P] [--preset NAME]``."""

from __future__ import annotations

import argparse
import sys


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Maglev Lab dashboard (viser, in the browser)")
    parser.add_argument("--host", default="127.0.0.1", help="bind address (default 127.0.0.1: this machine only)")
    parser.add_argument("--port", type=int, default=8080, help="port (default 8080)")
    parser.add_argument("--preset", default=None, help="preset to open (default xu2017; see `maglev presets`)")
    args = parser.parse_args(argv)
    from maglev_core.params import ParamError  # noqa: PLC0415

    try:
        from app.server import main as dashboard_main  # noqa: PLC0415
        return dashboard_main(host=args.host, port=args.port, preset=args.preset)
    except ParamError as exc:
        print(f"run_dashboard: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
