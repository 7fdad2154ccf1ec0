"""unimanip.perception — see DESIGN.md; built in a later issue."""
