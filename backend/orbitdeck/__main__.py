from orbitdeck.cli import main

raise SystemExit(main())
