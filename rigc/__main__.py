from rigc.cli import main

raise SystemExit(main())
