# Named places of the Willow Garage map (willow-full, 0.10 m/px, origin [0, 0, 0]).
# Illustrative names: drawn by eye on the map image, not taken from a floor plan.
# Polygons in metres in the map frame (x right, y up from the image's lower-left corner).
regions:
  - name: kitchen
    aliases: [cafeteria]
    polygon: [[9.8, 26.0], [19.4, 26.0], [19.4, 34.4], [9.8, 34.4]]
  - name: lobby
    aliases: [atrium]
    polygon: [[36.3, 26.8], [46.4, 26.8], [46.4, 34.3], [36.3, 34.3]]
  - name: robot lab
    aliases: [lab]
    polygon: [[36.6, 12.2], [49.4, 12.2], [49.4, 19.8], [36.6, 19.8]]
  - name: west lab
    polygon: [[3.4, 15.6], [14.6, 15.6], [14.6, 19.6], [3.4, 19.6]]
  - name: server room
    polygon: [[45.6, 47.0], [51.0, 47.0], [51.0, 49.4], [45.6, 49.4]]
  - name: south corridor
    polygon: [[19.5, 9.0], [34.3, 9.0], [34.3, 10.15], [19.5, 10.15]]
  - name: west corridor
    polygon: [[16.1, 10.4], [19.3, 10.4], [19.3, 20.0], [16.1, 20.0]]
  - name: north corridor
    polygon: [[19.5, 20.05], [34.5, 20.05], [34.5, 21.75], [19.5, 21.75]]
  - name: east corridor
    polygon: [[34.85, 11.9], [36.15, 11.9], [36.15, 20.0], [34.85, 20.0]]
  - name: north hallway
    polygon: [[20.5, 44.75], [45.0, 44.75], [45.0, 45.55], [20.5, 45.55]]
