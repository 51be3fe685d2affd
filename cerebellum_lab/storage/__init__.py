"""Files on disk: run folders (``run_dir``), files written whole (``atomic_files``) and readers that check
what they read (``file_checks``). Depends on nothing else of the project but ``errors``.
"""
