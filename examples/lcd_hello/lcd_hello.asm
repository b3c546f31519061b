; =====================================================================
; lcd_hello.asm -- "Hello, world!" on an HD44780 16x2 LCD, 4-bit interface
;                  PIC16F877A, 20 MHz crystal (HS)
;
; Pins (R/W of the LCD tied to ground: write only, so the busy flag
; cannot be read and every command is followed by a fixed wait)
;   RD4-RD7 -> LCD D4-D7 (RD0-RD3 unused, driven low)
;   RE0     -> LCD RS (0 = instruction, 1 = data)
;   RE1     -> LCD E  (data latched on the falling edge)
;   PORTE is analog after reset: ADCON1 = 0x06 makes all of PORTA/PORTE
;   digital. TRISE<4> (PSPMODE) must stay 0 for PORTD to be normal I/O.
;
; Power-on initialisation by instruction (HD44780U datasheet, Figure 24,
; 4-bit interface), waits at 20 MHz (Tcy = 200 ns):
;   wait 20 ms                          (> 15 ms after VDD reaches 4.5 V)
;   nibble 0x3 (8-bit), wait 5 ms       (> 4.1 ms)
;   nibble 0x3,         wait 200 us     (> 100 us)
;   nibble 0x3,         wait 200 us
;   nibble 0x2 (4-bit), wait 200 us     (from here: two nibbles per byte)
;   0x28 function set: 4-bit, 2 lines, 5x8 dots     wait 100 us (> 37 us)
;   0x0C display on, cursor off, blink off          wait 100 us
;   0x01 clear display                              wait 2 ms   (> 1.52 ms)
;   0x06 entry mode: increment, no display shift    wait 100 us
; Then "Hello, world!" from DDRAM 0x00 (line 1), 0xC0 = set DDRAM address
; 0x40 (line 2), "picsim", and the main loop idles.
;
; E timing: the E pulse is 3 Tcy = 600 ns high (PW_EH >= 450 ns) and the
; data are set up at least 1 Tcy = 200 ns before E rises (tAS >= 40 ns);
; E falls 600 ns after the data are stable (tDSW >= 195 ns).
; =====================================================================

        list    p=16f877a
        #include <p16f877a.inc>
        errorlevel -302         ; "register not in bank 0" (TRISD, TRISE, ADCON1)

        __CONFIG _HS_OSC & _WDT_OFF & _PWRTE_OFF & _BODEN_OFF & _LVP_OFF & _CP_OFF & _CPD_OFF & _DEBUG_OFF & _WRT_OFF

LCD_RS  equ     0               ; RE0
LCD_E   equ     1               ; RE1

; ---------------------------------------------------------------------
; RAM (bank 0)
; ---------------------------------------------------------------------
        cblock  0x20
        d1                      ; delay counters
        d2
        dms
        lcd_byte                ; byte being sent
        str_idx                 ; index into the string table
        endc

        org     0x0000
        goto    main

        org     0x0005          ; past the interrupt vector (not used here)
; ---------------------------------------------------------------------
; str_char: W = index -> W = character of the string table (0 ends a
; string). Computed goto with PCLATH from the table address, so the
; table may cross a 256-word boundary.
; ---------------------------------------------------------------------
str_char:
        movwf   str_idx
        movlw   HIGH str_tbl
        movwf   PCLATH
        movf    str_idx,w
        addlw   LOW str_tbl
        btfsc   STATUS,C
        incf    PCLATH,f
        movwf   PCL
str_tbl:
STR_HELLO equ   $ - str_tbl
        dt      "Hello, world!", 0
STR_PICSIM equ  $ - str_tbl
        dt      "picsim", 0

; ---------------------------------------------------------------------
; Delays (20 MHz: 5 Tcy per us). Each includes its call and return.
; ---------------------------------------------------------------------
; delay_100us: 500 Tcy = 100 us
;   call 2 + movlw/movwf 2 + loop (165 * 3 - 1 = 494) + return 2 = 500
delay_100us:
        movlw   .165
        movwf   d1
d100_loop:
        decfsz  d1,f
        goto    d100_loop
        return

; delay_ms: W = number of milliseconds (1..255), a little longer:
;   each ms = 2 + 10 * 500 (delay_100us) + 29 (inner loop) + 3 = 5,034 Tcy
;   = 1.0068 ms (the last one 1 Tcy less), + 4 Tcy call/set-up/return

delay_ms:
        movwf   dms
dms_loop:
        movlw   .10
        movwf   d2
dms_inner:
        call    delay_100us
        decfsz  d2,f
        goto    dms_inner
        decfsz  dms,f
        goto    dms_loop
        return

; ---------------------------------------------------------------------
; LCD
; ---------------------------------------------------------------------
; lcd_nibble: put W<7:4> on D7:D4 and pulse E (RS as already set)
lcd_nibble:
        andlw   0xF0            ; the data nibble on RD7:RD4, RD3:RD0 = 0
        movwf   PORTD           ; data first (set-up before E rises)
        bsf     PORTE,LCD_E     ; E high ...
        nop
        nop                     ; ... for 3 Tcy = 600 ns
        bcf     PORTE,LCD_E     ; falling edge: the LCD latches D7:D4
        return

; lcd_write: send the byte in W as two nibbles, high first, then wait
; 100 us (every instruction but clear/home takes 37 us)
lcd_write:
        movwf   lcd_byte
        call    lcd_nibble      ; high nibble (lcd_nibble masks W<3:0>)
        swapf   lcd_byte,w
        call    lcd_nibble      ; low nibble
        goto    delay_100us     ; (tail call: its return returns for us)

; lcd_cmd: W = instruction (RS = 0)
lcd_cmd:
        bcf     PORTE,LCD_RS
        goto    lcd_write

; lcd_data: W = character (RS = 1)
lcd_data:
        bsf     PORTE,LCD_RS
        goto    lcd_write

; lcd_puts: W = index of a 0-terminated string in str_tbl
lcd_puts:
        movwf   str_idx
puts_loop:
        movf    str_idx,w
        call    str_char
        clrf    PCLATH          ; back to page 0 after the table jump
        iorlw   0
        btfsc   STATUS,Z
        return                  ; 0: end of the string
        incf    str_idx,f       ; (str_char only reads str_idx on entry)
        call    lcd_data
        goto    puts_loop

; ---------------------------------------------------------------------
; Set-up
; ---------------------------------------------------------------------
main:
        clrf    PORTD
        clrf    PORTE           ; RS = 0, E = 0
        bsf     STATUS,RP0      ; bank 1
        movlw   0x06            ; ADCON1: PCFG = 011x, all pins digital
        movwf   ADCON1
        clrf    TRISD           ; PORTD outputs
        clrf    TRISE           ; TRISE: PSPMODE = 0, RE0-RE2 outputs
        bcf     STATUS,RP0      ; bank 0

        ; --- HD44780 power-on initialisation (4-bit) ---
        movlw   .20
        call    delay_ms        ; > 15 ms after power-on
        bcf     PORTE,LCD_RS    ; instructions
        movlw   0x30
        call    lcd_nibble      ; function set (8-bit) #1
        movlw   .5
        call    delay_ms        ; > 4.1 ms
        movlw   0x30
        call    lcd_nibble      ; #2
        call    delay_100us
        call    delay_100us     ; > 100 us
        movlw   0x30
        call    lcd_nibble      ; #3
        call    delay_100us
        call    delay_100us
        movlw   0x20
        call    lcd_nibble      ; function set: 4-bit interface
        call    delay_100us
        call    delay_100us

        movlw   0x28            ; function set: 4-bit, 2 lines, 5x8 font
        call    lcd_cmd
        movlw   0x0C            ; display on, cursor off, blink off
        call    lcd_cmd
        movlw   0x01            ; clear display (and DDRAM address 0)
        call    lcd_cmd
        movlw   .2
        call    delay_ms        ; clear needs 1.52 ms
        movlw   0x06            ; entry mode: increment, no shift
        call    lcd_cmd

        ; --- text ---
        movlw   STR_HELLO
        call    lcd_puts        ; line 1 from DDRAM 0x00
        movlw   0x80 | 0x40     ; set DDRAM address 0x40: line 2
        call    lcd_cmd
        movlw   STR_PICSIM
        call    lcd_puts

; ---------------------------------------------------------------------
; Main loop: the LCD keeps showing the text by itself.
; ---------------------------------------------------------------------
idle:
        goto    idle

        end
