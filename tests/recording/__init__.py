"""The Rerun recording and the viewer: geometry, plan pages, the web viewer."""
