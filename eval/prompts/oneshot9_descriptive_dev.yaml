# Development commands for tuning the descriptive prompt classifier (issue #23).  The reported
# numbers come from oneshot9_descriptive.yaml (held out); this file is what tuning looked at.
known:
  nut:
    - the hexagon nut
    - hand me the metal nut for the bolt
    - grab the six-sided thing with a threaded hole
    - i need a nut
    - give me the little hex
  pen:
    - give me something to write down a number
    - the ballpoint please
    - grab the writing pen
    - pass me the ink pen
    - hand me the biro
  eraser:
    - the rubber please
    - something to rub out my pencil drawing
    - grab the pencil eraser
    - hand me the eraser rubber
    - i need to erase this
  screw:
    - give me one of the screws
    - the threaded fastener for wood
    - a screw for the cabinet please
    - grab the little metal screw
    - i need something to screw into this plank
  screwdriver:
    - a tool to turn a screw
    - hand me the screw driver
    - the driver with the cross tip
    - i need to unscrew this
    - grab the tool for tightening screws
  spoon:
    - something to stir the tea
    - the teaspoon please
    - a spoon to eat with
    - give me the scoop for sugar
    - hand me the cutlery for soup
  glue_stick:
    - the glue please
    - something to stick these papers
    - grab the paper adhesive
    - hand me the pritt
    - i need to glue this
  usb_stick:
    - the flash stick
    - hand me the usb
    - something to save my files on
    - the memory drive please
    - grab the thumbdrive
  lip_corrector:
    - the white out pen
    - something to correct a mistake in ink
    - hand me the correction fluid pen
    - the tippex please
    - i need to cover this ink mistake
unknown:
  - the thing for cutting bread
  - give me the hair comb
  - pass me the battery
  - hand me the coin
  - the tool for sawing wood
  - the crayon please
  - give me the mouse for the computer
  - something to drink water from
  - grab the cable tie
  - the sandpaper please
