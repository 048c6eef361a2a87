# python -m pipeline --help: the menu that pipeline/menu.py reads from the config folder.
template: ${menu:}
