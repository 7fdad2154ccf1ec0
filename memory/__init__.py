"""unimanip.memory — see DESIGN.md; built in a later issue."""
