"""RoMeO's mechanisms on top of the VO engine: metric initialisation from a monocular
depth prior, the depth-regularised BA (Eq. 1), its adaptive gate (Eq. 2), and the MVS
prior with its trigger (Eq. 3). They plug into :class:`methods.vo.engine.VOEngine` through
its ``DepthSource`` hooks (:mod:`methods.romeo.guidance`), reading the engine's read-only
window view and changing depths only through ``VOEngine.set_keyframe_depth``; the engine
itself is unchanged between DROID-VO and RoMeO. These are RoMeO-VO's internals: only
``methods/romeo_vo.py`` imports them."""
