from rigc.cli import console

console()
