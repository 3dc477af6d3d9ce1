"""The paper's thrust laws, one module per family; each ``design_*`` returns a :class:`Trajectory`.

- ``ballistic``: bounded 2:1 ellipse and projected circular orbit (§2, eq 2)
- ``static``: artificial equilibria (§3, eq 4-6)
- ``circular``: forced circular relative orbits, single-axis (eq 7) and general (eq 8-9)
- ``out_of_plane``: modified out-of-plane motion (§4.2, eq 10-12)
- ``sun_tracking``: Sun-vector tracking orbit (§4.3, eq 13)
- ``transfers``: ballistic and low-thrust transfers between displaced NKOs (§5)
"""
