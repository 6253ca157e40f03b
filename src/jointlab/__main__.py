"""`python -m jointlab` runs the command-line interface."""

from jointlab.cli import main

raise SystemExit(main())
