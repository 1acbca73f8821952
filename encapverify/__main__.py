import sys

from encapverify.cli import main

sys.exit(main())
