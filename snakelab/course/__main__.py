"""``python -m snakelab.course build [--check]``."""

import sys

from snakelab.course import main

sys.exit(main(sys.argv[1:]))
