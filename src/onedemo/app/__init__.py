"""The use cases of onedemo, one module each, over the pure packages and the adapters below them.

Learn logs into a library (:mod:`onedemo.app.learn`), plan into a folder (:mod:`onedemo.app.plan`), simulate a
folder (:mod:`onedemo.app.simulate`), the built-in demo (:mod:`onedemo.app.demo`, with the ready-made
situations of :mod:`onedemo.app.scenarios`) and the paper's campaign (:mod:`onedemo.app.campaign`). The command
line, the tests and the teach pendant call these same functions; nothing below this layer imports it.
"""
