"""The `lfd` command line: one thin module per verb, registered in `lfd.cli.main.VERBS`."""
