"""``python -m rn_gym.cli``, the `rn-gym` command."""

import sys

from rn_gym.cli import main

sys.exit(main())
