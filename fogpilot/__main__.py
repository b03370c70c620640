from fogpilot.cli import main

raise SystemExit(main())
