from seatmodel.cli import main

raise SystemExit(main())
