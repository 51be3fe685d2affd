"""``python -m cerebellum_lab [overrides]``: the same as the ``cerebellum-lab`` command."""

from cerebellum_lab.apps.main import main

if __name__ == "__main__":
    main()
