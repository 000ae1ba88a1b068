from rtunit.cli import main

raise SystemExit(main())
