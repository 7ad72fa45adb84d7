"""``python -m symsup``."""
import sys

from symsup.cli import main

sys.exit(main())
