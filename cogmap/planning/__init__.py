"""Routes round the walls: read off the map's drawing by hand-written code (route), or planned by
internal simulation, chains of imagined legs between the map's places (imagined_route)."""
