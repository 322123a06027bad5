from nanoptera.cli import main

raise SystemExit(main())
