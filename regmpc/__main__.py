import sys

from regmpc.cli import main

sys.exit(main())
