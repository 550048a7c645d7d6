"""The `twin` command line: the top floor, above the core (twin), the scenarios (twin.scenarios) and the
policies (policies). main.py has the parser and the commands; bench.py `twin bench`."""
