"""unimanip.tools — see DESIGN.md; built in a later issue."""
