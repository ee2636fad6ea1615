from pytest_enps.cli import main

raise SystemExit(main())
