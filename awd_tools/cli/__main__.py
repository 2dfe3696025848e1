"""``python -m awd_tools.cli``: the ``awd`` command."""

from . import main

raise SystemExit(main())
