"""Subcommands of the encapverify command line."""
