"""Routes round the walls: read off the map's drawing (route), or planned by imagined legs
(imagined_route)."""
