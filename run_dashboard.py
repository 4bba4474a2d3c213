"""Start the Maglev Lab dashboard: ``python run_dashboard.py [--host H] [--port P] [--preset NAME]``.

The same as ``maglev dashboard``: the flags are defined once, in ``maglev_core/cli.py``.
"""

from __future__ import annotations

import sys

from maglev_core.cli import main

if __name__ == "__main__":
    sys.exit(main(["dashboard", *sys.argv[1:]]))
