import sys

from regmpc.app.cli import main

sys.exit(main())
