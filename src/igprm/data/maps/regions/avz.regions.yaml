# Named places of the AVZ floor SLAM map (avz, 0.05 m/px, origin [0, 0, 0]).
# Illustrative names: drawn by eye on the map image; the real room uses are not known.
# Polygons in metres in the map frame (x right, y up from the image's lower-left corner).
regions:
  - name: west corridor
    polygon: [[0.5, 14.2], [20.5, 14.2], [20.5, 16.3], [0.5, 16.3]]
  - name: east corridor
    polygon: [[21.0, 15.0], [33.5, 15.0], [33.5, 17.1], [21.0, 17.1]]
  - name: atrium
    aliases: [hall, lobby]
    polygon: [[38.9, 8.0], [45.0, 8.0], [45.0, 14.0], [38.9, 14.0]]
  - name: kitchen
    polygon: [[0.4, 16.6], [4.9, 16.6], [4.9, 23.4], [0.4, 23.4]]
  - name: office
    polygon: [[7.7, 17.0], [10.9, 17.0], [10.9, 23.3], [7.7, 23.3]]
  - name: lab
    polygon: [[11.3, 17.0], [16.9, 17.0], [16.9, 23.3], [11.3, 23.3]]
  - name: seminar room
    polygon: [[17.4, 17.0], [20.6, 17.0], [20.6, 23.2], [17.4, 23.2]]
  - name: server room
    polygon: [[0.3, 8.2], [2.9, 8.2], [2.9, 13.8], [0.3, 13.8]]
