"""``python -m encapverify.proofs --write | --check``: the committed proof files."""

from encapverify.proofs.artefacts import main

raise SystemExit(main())
