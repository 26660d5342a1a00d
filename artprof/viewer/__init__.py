"""Rerun: `recorder` turns the wire's messages into a recording, with `geometry` (meshes, boxes,
point clouds), `layout` (the viewer's blueprint) and `plan` (the planner's pages); `server` finds
the `rerun` executable and serves a recording to the web viewer on the loopback interface."""
