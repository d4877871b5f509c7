# Named places of the AWS RoboMaker bookstore map (aws-bookstore, 0.05 m/px, origin [-10, -10, 0]).
# Illustrative names: drawn by eye on the map image (shelves, tables and aisles of a simulated
# bookstore); the world's own room uses are not labelled in the map.
# Polygons in metres in the map frame (x right, y up from the image's lower-left corner).
regions:
  - name: cafe
    aliases: [coffee corner]
    polygon: [[-7.45, 0.35], [-4.35, 0.35], [-4.35, 5.7], [-7.45, 5.7]]
  - name: checkout
    aliases: [tills]
    polygon: [[3.9, -5.65], [7.0, -5.65], [7.0, 0.15], [3.9, 0.15]]
  - name: children's section
    aliases: [kids corner]
    polygon: [[-7.45, -6.1], [-1.65, -6.1], [-1.65, -1.85], [-7.45, -1.85]]
  - name: middle aisle
    polygon: [[-4.1, 1.35], [-0.65, 1.35], [-0.65, 2.75], [-4.1, 2.75]]
  - name: staff area
    polygon: [[-4.1, 3.8], [-0.1, 3.8], [-0.1, 7.25], [-4.1, 7.25]]
