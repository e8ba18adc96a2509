"""``python -m centripush.design.cli``: the ``centripush`` command."""

from centripush.design.cli import main

raise SystemExit(main())
