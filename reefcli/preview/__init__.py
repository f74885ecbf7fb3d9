"""`reefcli preview`: the live swim-through window over a baked workspace, drawn by the same
Renderer as `reefcli render`, with a HUD, picking, toggles, scripted sessions and, with
``--watch``, live shader and species edits (the build reruns an edited species in a worker
process).

Modules: window (GLFW window and input), rig (the swim camera), state (toggles, filter,
detail while moving), overlay (2D layers on GL), hud, pick, keys, script, live (watchfiles
and the rebuild worker), commands (keys, script actions, edits), session (the loop), run.
"""
