"""Spoken commands (seed 003 §3.2 used Whisper; here offline PocketSphinx with a command grammar).

    from lfd.speech.listen import Listener
    ear = Listener(["pen", "screwdriver"])                  # grammar and pronunciations from the names
    ear.transcribe_file("cmd.wav").text                      # 'pick up the screwdriver', or None

- `audio`: WAV reading, resampling to the model's 16 kHz, the speech-activity check;
- `lexicon`: pronunciations from PocketSphinx's CMU dictionary, derived for words it lacks;
- `grammar`: the JSGF grammar of the prompt classifier's command templates and object names;
- `listen`: the decoder; `synth`: espeak-ng test commands with noise at a chosen SNR.
"""
